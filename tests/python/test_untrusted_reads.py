"""Reading a results folder or a scene from Python never blocks on a FIFO or device: a file
that is not a regular file is refused with a ValueError naming it (docs/untrusted-input.md).
Each case runs in a child Python with a time limit, so the version that blocked fails instead
of hanging the suite."""
import os
import subprocess
import sys
import textwrap

import pytest

TMP = os.environ.get("ROUGHGAS_TEST_TMP", "/tmp")


def run_child(code, cwd):
    env = dict(os.environ)
    try:
        return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=cwd, env=env,
                              capture_output=True, text=True, timeout=20)
    except subprocess.TimeoutExpired:
        pytest.fail("blocked for 20 s reading a FIFO")


@pytest.fixture
def folder(tmp_path_factory):
    os.makedirs(TMP, exist_ok=True)
    return tmp_path_factory.mktemp("untrusted-reads", numbered=True)


@pytest.mark.parametrize("name", ["summary.json", "sweep.json"])
def test_a_fifo_in_a_results_folder_is_refused_by_load(folder, name):
    os.mkfifo(folder / name)
    if name == "summary.json":
        (folder / "replicas.csv").write_text("replica\n")
    p = run_child(f"""
        import roughgas
        try:
            roughgas.load({str(folder)!r})
        except ValueError as e:
            print("ValueError:", e)
        """, folder)
    assert "ValueError:" in p.stdout, p.stdout + p.stderr
    assert "not a regular file" in p.stdout
    assert name in p.stdout


def test_a_fifo_as_the_scene_is_refused(folder):
    os.mkfifo(folder / "scene.toml")
    p = run_child(f"""
        import roughgas
        for call in (roughgas.resolve, roughgas.theory):
            try:
                call({str(folder / "scene.toml")!r})
            except ValueError as e:
                print("ValueError:", e)
        """, folder)
    assert p.stdout.count("ValueError:") == 2, p.stdout + p.stderr
    assert "not a regular file" in p.stdout
