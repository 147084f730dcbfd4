import subprocess
import sys

import pytest

from pc_bridge.params import ParamError, Params


def test_loads_the_checked_in_file():
    p = Params.load()
    assert p.get("finger.link_half_length_m") == [0.028, 0.019, 0.016]
    assert len(p.hash) == 8


def test_unknown_name_is_a_clear_error():
    with pytest.raises(ParamError, match="no parameter 'finger.nope'"):
        Params.load().get("finger.nope")


def test_malformed_file_is_a_clear_error(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[a]\nx = = 1\n")
    with pytest.raises(ParamError, match="bad.toml"):
        Params.load(bad)


def test_generated_header_matches_the_file(tmp_path, repo):
    out = tmp_path / "exo_params.h"
    subprocess.run([sys.executable, str(repo / "tools/gen_params.py"),
                    str(repo / "params/exo_digit.toml"), str(out)], check=True)
    text = out.read_text()
    assert f'#define EXO_PARAMS_HASH "{Params.load().hash}"' in text
    assert "#define EXO_FINGER_LINK_HALF_LENGTH_M_0 0.028f" in text
