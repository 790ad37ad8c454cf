"""A tiny 3D scene (rough spheres, system.dimension = 3) through the Python module: it runs,
says it is 3D (summary, theory), books injection against dissipation, and compares g(2a)
with Carnahan-Starling, not Henderson."""
import pytest

import roughgas

SPHERES = """
[system]
dimension = 3
N = 64
volume_fraction = 0.2
[collision]
r = 0.5
r_t = 1.0
[driving.rotational]
f_dr = 20.0
T_dr = 1.0
[run]
replicas = 2
seed = 4
equilibrate = 20
sample = 50
samples = 20
[observe]
bins = 40
bootstrap = 19
structure = true
"""


def test_tiny_3d_scene_runs_and_says_it_is_3d(tmp_path):
    scene = tmp_path / "spheres.toml"
    scene.write_text(SPHERES)
    r = roughgas.run(str(scene), threads=2, out=tmp_path / "out")
    s = r.summary
    assert s["dimension"] == 3
    assert s["theory"]["dimension"] == 3
    assert roughgas.theory(str(scene))["dimension"] == 3
    o = s["observables"]
    # Each kick raises T_rot = I<omega^2>/3 by T_dr: injection per sphere (3/2) f_dr T_dr = 30.
    assert o["injection_rate"]["value"] == pytest.approx(30.0, rel=0.1)
    assert o["dissipation_rate"]["value"] == pytest.approx(o["injection_rate"]["value"], rel=0.1)
    # Spheres: Carnahan-Starling's contact value at phi = 0.2 is 0.9/0.512, and no S(k).
    ref = s["structure"]["reference"]
    assert ref["g_contact_carnahan_starling"] == pytest.approx(0.9 / 0.512, rel=1e-12)
    assert "S_k_min" not in o
    assert o["g_contact"]["value"] > 1.0
