"""tools/control/profile_report.py: a pc_profile histogram summed by function per call."""
import subprocess
import sys
from pathlib import Path

REPORT = Path(__file__).resolve().parents[2] / "tools" / "control" / "profile_report.py"

NM = """\
00000000 T __vectors
00000100 T controller_step
00000180 t helper_label
00000200 T ctl_kernel
"""


def run(tmp_path, hist):
    (tmp_path / "h").write_text(hist)
    (tmp_path / "nm").write_text(NM)
    return subprocess.run([sys.executable, str(REPORT), str(tmp_path / "h"), str(tmp_path / "nm"), "t"],
                          capture_output=True, text=True)


def test_cycles_are_summed_by_the_function_that_holds_each_address(tmp_path):
    r = run(tmp_path, "100 30\n17e 10\n180 4\n202 100\n20a 60\ncalls 2\n")
    assert r.returncode == 0, r.stderr
    rows = [line.split() for line in r.stdout.splitlines()[1:]]
    assert rows == [["80.0", "ctl_kernel"], ["20.0", "controller_step"], ["2.0", "helper_label"],
                    ["102.0", "total"]]


def test_a_profile_without_calls_is_an_error(tmp_path):
    r = run(tmp_path, "100 30\ncalls 0\n")
    assert r.returncode != 0
    assert "never called" in r.stderr
