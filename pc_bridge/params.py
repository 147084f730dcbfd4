"""The model parameter file, params/exo_digit.toml, as the PC side sees it.

Values are addressed as "section.key", exactly as host_sim does (host_sim/common/params.hpp).
"""
from __future__ import annotations

import hashlib
import os
import tomllib
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
DEFAULT_PATH = REPO_ROOT / "params" / "exo_digit.toml"


class ParamError(ValueError):
    pass


class Params:
    def __init__(self, data: dict, origin: str, digest: str):
        self._data = data
        self.origin = origin
        self.hash = digest  # first 8 hex digits of SHA-256, as the firmware's $info reports

    @classmethod
    def load(cls, path: str | os.PathLike | None = None) -> "Params":
        path = Path(path or os.environ.get("EXO_PARAMS") or DEFAULT_PATH)
        try:
            raw = path.read_bytes()
            data = tomllib.loads(raw.decode("utf-8"))
        except OSError as err:
            raise ParamError(f"cannot read parameter file {path}: {err}") from err
        except tomllib.TOMLDecodeError as err:
            raise ParamError(f"{path}: {err}") from err
        return cls(data, str(path), hashlib.sha256(raw).hexdigest()[:8])

    def __contains__(self, name: str) -> bool:
        section, _, key = name.partition(".")
        return key in self._data.get(section, {})

    def get(self, name: str):
        section, _, key = name.partition(".")
        try:
            return self._data[section][key]
        except KeyError:
            raise ParamError(f"{self.origin}: no parameter '{name}'") from None

    def names(self) -> list[str]:
        return sorted(f"{s}.{k}" for s, t in self._data.items() for k in t)
