"""tools/check-layers.py on hand-made trees: an include that runs upwards, or between two
folders of one rank, fails with its file and line; downward ones and the real tree pass."""
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "tools" / "check-layers.py"


def check(root):
    p = subprocess.run([sys.executable, str(SCRIPT), str(root)], capture_output=True, text=True,
                       timeout=60)
    return p.returncode, p.stdout, p.stderr


@pytest.fixture
def tree(tmp_path, write):
    (tmp_path / "kernels").mkdir()
    write(tmp_path / "src" / "sim" / "Simulation.hpp", '#include "kernels/K.hpp"\n')
    write(tmp_path / "src" / "app" / "Main.cpp", '#include "sim/Simulation.hpp"\n#include <x>\n')
    return tmp_path


def test_downward_includes_pass(tree):
    assert check(tree)[0] == 0


def test_an_upward_include_fails_with_its_file_and_line(tree, write):
    write(tree / "src" / "sim" / "Observables.cpp", '// x\n#include "app/Main.hpp"\n')
    code, _, err = check(tree)
    assert code == 1
    assert "src/sim/Observables.cpp:2: sim/ includes app/, which is not below it" in err


def test_folders_of_one_rank_may_not_include_each_other(tree, write):
    write(tree / "src" / "model" / "Law.hpp", '#include "parallel/Share.hpp"\n')
    assert check(tree)[0] == 1


def test_an_unknown_folder_fails(tree, write):
    write(tree / "src" / "gui" / "Window.cpp", "\n")
    code, _, err = check(tree)
    assert code == 1 and "'gui' has no place in the layer order" in err


def test_the_checkout_itself_passes():
    code, out, err = check(ROOT)
    assert code == 0, err
    assert "every include runs downwards" in out
