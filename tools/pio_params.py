"""PlatformIO pre-script: generate exo_params.h from params/exo_digit.toml (as CMake and make do)."""
import subprocess
import sys

Import("env")  # noqa: F821  (provided by PlatformIO's SCons)

root = env.subst("$PROJECT_DIR")  # noqa: F821
subprocess.check_call([sys.executable, f"{root}/tools/gen_params.py",
                       f"{root}/params/exo_digit.toml", f"{root}/build/pio/gen/exo_params.h"])
