"""Shared fixtures of the chute_tools tests: files of hand-made run folders under tmp_path, and
the commands run in this process or through the tools/chute-tools entry script."""
import collections
import os
import subprocess
import sys
from pathlib import Path

import pytest

ENTRY = Path(__file__).resolve().parents[2] / "tools" / "chute-tools"

Result = collections.namedtuple("Result", "code out err")


@pytest.fixture
def write():
    """write(path, text): the file, with its folders made, as a hand-made run folder needs."""
    def write_text(path, text):
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    return write_text


@pytest.fixture
def command(capsys):
    """command(module, *args): module.main(args) in this process; its code, stdout, stderr."""
    def run(module, *args):
        code = module.main([str(a) for a in args])
        out, err = capsys.readouterr()
        return Result(code, out, err)
    return run


@pytest.fixture
def entry():
    """entry(*args, env=None): tools/chute-tools (entry.script) run by this interpreter as a
    program, as the C++ code runs it; its code, stdout, stderr."""
    def run(*args, env=None):
        env = dict(os.environ if env is None else env, PYTHONIOENCODING="utf-8")
        p = subprocess.run([sys.executable, str(ENTRY), *map(str, args)], env=env,
                           capture_output=True, encoding="utf-8", timeout=300)
        return Result(p.returncode, p.stdout, p.stderr)
    run.script = ENTRY
    return run


@pytest.fixture
def without_matplotlib(tmp_path, write):
    """An environment in which `import matplotlib` fails as it does where it is not installed:
    a package of that name first on PYTHONPATH (ahead of the installed one) that raises."""
    shadow = tmp_path / "no-matplotlib"
    write(shadow / "matplotlib" / "__init__.py",
          'raise ModuleNotFoundError("No module named \'matplotlib\'", name="matplotlib")\n')
    old = os.environ.get("PYTHONPATH")
    return dict(os.environ, PYTHONPATH=str(shadow) + (os.pathsep + old if old else ""))
