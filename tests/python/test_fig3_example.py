"""examples/fig3.py run headless (Agg): it writes a PNG of the expected size that is not blank,
and prints the fitted exponents with their errors."""
import os
import struct
import subprocess
import sys

import numpy as np

SRC = os.environ.get("ROUGHGAS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    return struct.unpack(">II", head[16:24])


def test_fig3_example_writes_its_figure(tmp_path):
    png = tmp_path / "fig3.png"
    env = {**os.environ, "MPLBACKEND": "Agg", "MPLCONFIGDIR": str(tmp_path / "mpl")}
    p = subprocess.run([sys.executable, os.path.join(SRC, "examples", "fig3.py"), "--quick",
                        "--threads", "2", "--png", str(png)],
                       capture_output=True, text=True, env=env, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "alpha_omega = " in p.stdout and "alpha_v = " in p.stdout
    # figsize 10.4 x 5.4 in at 150 dpi.
    assert png_size(png) == (1560, 810)
    import matplotlib.image
    img = matplotlib.image.imread(str(png))[..., :3]
    dark = (img.mean(axis=2) < 0.8).mean()
    assert 0.01 < dark < 0.5, dark  # drawn on, but not a filled rectangle
    # Both panels carry data: each half of the image has ink in its plot area.
    h, w = img.shape[:2]
    for half in (img[: h * 3 // 4, : w // 2], img[: h * 3 // 4, w // 2:]):
        assert (half.mean(axis=2) < 0.8).mean() > 0.01
    # Coloured markers and curves (not only black axes and text).
    sat = img.max(axis=2) - img.min(axis=2)
    assert (sat > 0.3).mean() > 0.002


def test_readme_example_is_examples_readme_py():
    """The README's "From Python" code block is examples/readme.py, verbatim."""
    with open(os.path.join(SRC, "README.md")) as f:
        readme = f.read()
    section = readme[readme.index("## From Python"):]
    block = section[section.index("```python\n") + 10:]
    block = block[:block.index("```\n")]
    with open(os.path.join(SRC, "examples", "readme.py")) as f:
        assert f.read() == block
