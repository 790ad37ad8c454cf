"""The Python module against the command line: same numbers, same messages, same files; the
GIL released while simulating; Ctrl-C; the histogram and replica records against the laws
they must obey (sample counts, normalisation, the ensemble mean of the replica means)."""
import _thread
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import roughgas

EXE = os.environ.get("ROUGHGAS_EXE", "build/roughgas")
SRC = os.environ.get("ROUGHGAS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
DEMO = os.path.join(SRC, "scenes", "demo.toml")

# A small, fast version of the demo: 4 replicas of N = 128 (about 60 k collisions).
SMALL = {"system.N": 128, "run.replicas": 4, "run.equilibrate": 50, "run.sample": 200,
         "run.samples": 50, "observe.bootstrap": 99, "observe.bins": 60,
         "observe.snapshot": False}
SMALL_SETS = [f"{k}={str(v).lower() if isinstance(v, bool) else v}" for k, v in SMALL.items()]


def cli(*args, check=True):
    p = subprocess.run([EXE, *args], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"{args}: exit {p.returncode}: {p.stderr}")
    return p


def sets_args(sets):
    return [a for s in sets for a in ("--set", s)]


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    out = tmp_path_factory.mktemp("py") / "small"
    return roughgas.run(DEMO, set=SMALL, threads=2, out=out)


def test_version_is_the_command_lines():
    assert roughgas.__version__ in cli("--version").stdout
    assert roughgas.__version__.startswith("0.")


def test_result_parts(small):
    obs = small.observables
    for key in ("T_tr", "T_rot", "R", "alpha_omega", "alpha_v"):
        o = obs[key]
        # A fitted exponent carries the goodness of fit of its fit.
        gof = {"chi2_lambda", "ndf", "p_value_toys"} if key.startswith("alpha_") else set()
        both = {"text_statistical", "systematic"} if key.startswith("alpha_") else set()
        assert set(o) == {"value", "error", "text", "method"} | gof | both
        assert math.isfinite(o["value"]) and o["error"] > 0 and o["text"] and o["method"]
    for key in ("alpha_omega", "alpha_v"):
        # Copied into a paper, text keeps the fit-range systematic beside the statistical error.
        o, s = obs[key], small.summary["observables"][key]
        assert o["text"] == s["text_with_systematic"] == o["text_statistical"] + o["text"][
            len(o["text_statistical"]):] and o["text"].count("(") == 2
        assert o["text_statistical"] == s["text"] and o["systematic"] > 0
    for key in ("alpha_omega", "alpha_v"):
        fit = small.fits[key[len("alpha_"):]]["default"]
        assert obs[key]["chi2_lambda"] == fit["chi2_lambda"] and obs[key]["ndf"] == fit["ndf"] > 0
    # The Sonine coefficient beside its kurtosis.
    assert obs["a2_v"]["value"] == pytest.approx(obs["kurtosis_v"]["value"] / 3 - 1, abs=1e-12)
    assert small.summary["replicas"] == 4
    assert small.summary["scene"]["system"]["N"] == 128
    assert small["R"] == obs["R"]
    rows = small.replicas
    assert [r["replica"] for r in rows] == [0, 1, 2, 3]
    assert all(r["status"] == "ok" for r in rows)
    # The ensemble means are means of the replica means (equal weights).
    for key in ("T_tr", "T_rot"):
        assert np.mean([r[key] for r in rows]) == pytest.approx(obs[key]["value"], rel=1e-12)
    # One standard error can never be smaller than ... zero; and the replicas must scatter.
    assert np.std([r["T_tr"] for r in rows]) > 0


def test_histogram_counts_every_sample(small):
    N, samples, replicas = 128, 50, 4
    # Each sampling instant puts every particle's omega in the omega histogram and both
    # velocity components of every particle in the v histogram.
    for name, per_particle in (("omega", 1), ("v", 2)):
        h = small.histogram(name)
        assert len(h.edges) == len(h.counts) + 1 == 61
        assert np.all(np.diff(h.edges) > 0)
        assert h.total == N * per_particle * samples * replicas
        width = np.diff(h.edges)
        inside = h.counts.sum() / h.total
        assert float((h.density() * width).sum()) == pytest.approx(inside, rel=1e-12)
        # Scaled by the snapshot's mean and sigma: mean 0, variance 1 per snapshot, so the
        # histogram's second moment is 1 up to binning and the clipped tails.
        c = h.centers
        m2 = float((h.counts * c**2).sum() / h.counts.sum())
        assert m2 == pytest.approx(1.0, abs=0.05)
    with pytest.raises(ValueError, match="histogram 'x'"):
        small.histogram("x")


def test_same_numbers_as_the_command_line(small, tmp_path):
    out = tmp_path / "cli"
    cli("run", DEMO, *sets_args(SMALL_SETS), "--threads", "1", "--quiet", "--out", str(out))
    with open(out / "summary.json") as f:
        s = json.load(f)
    # Bit-identical for any thread count (Python used 2 threads, the CLI 1).
    assert s["observables"].keys() == small.summary["observables"].keys()
    for k, o in s["observables"].items():
        assert o["value"] == small.summary["observables"][k]["value"], k
        assert o["text"] == small.summary["observables"][k]["text"], k
    assert s["scene"] == small.summary["scene"]
    # And the files run(out=) wrote are the command line's files (cpu_s aside).
    for name in ("histograms.csv", "timeseries.csv"):
        with open(out / name) as a, open(os.path.join(small.dir, name)) as b:
            assert a.read() == b.read(), name
    cli_rows = roughgas.load(out).replicas
    assert [{k: v for k, v in r.items() if k != "cpu_s"} for r in cli_rows] == \
        [{k: v for k, v in r.items() if k != "cpu_s"} for r in small.replicas]


def test_load_reads_a_cli_folder(small):
    again = roughgas.load(small.dir)
    assert again.summary == small.summary
    assert again.replicas == small.replicas
    h1, h2 = again.histogram("omega"), small.histogram("omega")
    assert np.array_equal(h1.counts, h2.counts) and np.array_equal(h1.edges, h2.edges)
    with pytest.raises(FileNotFoundError, match="no summary.json"):
        roughgas.load(os.path.dirname(small.dir))
    # Series are numpy arrays, one entry per (replica, sampling instant).
    ts = again.timeseries
    assert isinstance(ts["T_tr"], np.ndarray) and ts["T_tr"].dtype == float
    assert len(ts["T_tr"]) == len(ts["replica"]) == 4 * 50
    assert set(np.unique(ts["replica"])) == {0, 1, 2, 3}


def test_dict_scene_is_the_file_scene():
    import tomllib
    with open(DEMO, "rb") as f:
        d = tomllib.load(f)
    a = roughgas.run(d, set=SMALL, threads=1)
    b = roughgas.run(DEMO, set=SMALL, threads=1)
    assert a.dir is None
    assert {k: o["value"] for k, o in a.observables.items()} == \
        {k: o["value"] for k, o in b.observables.items()}
    # The resolved scene of a summary can be passed back.
    c = roughgas.run(b.scene, threads=1)
    assert c.observables["T_tr"]["value"] == b.observables["T_tr"]["value"]


def test_bad_input_raises_value_error_with_the_cli_message():
    cases = [
        ({"collision.r": 1.5}, DEMO),
        ({"collsion.r": 0.5}, DEMO),
        ({"system.N": 1.5}, DEMO),
    ]
    for sets, scene in cases:
        p = cli("theory", scene, *sets_args([f"{k}={v}" for k, v in sets.items()]), check=False)
        assert p.returncode == 2
        message = p.stderr.strip().removeprefix("roughgas: ")
        # The same message, with the override said as the call gives it: set["KEY"] = VALUE.
        (key, value), = sets.items()
        message = message.replace(f"--set {key}={value}", f'set["{key}"] = {value}')
        assert "--set" not in message
        with pytest.raises(ValueError) as e:
            roughgas.run(scene, set=sets)
        assert str(e.value) == message
        with pytest.raises(ValueError) as e:
            roughgas.theory(scene, set=sets)
        assert str(e.value) == message
    # A missing file is Python's own error, naming the path.
    with pytest.raises(FileNotFoundError, match="no such file") as e:
        roughgas.run("no/such/scene.toml")
    assert e.value.filename == "no/such/scene.toml"
    with pytest.raises(FileNotFoundError):
        roughgas.load("no/such/folder")
    with pytest.raises(ValueError, match="system.bogus"):
        roughgas.run({"system": {"bogus": 1}})
    with pytest.raises(ValueError, match="threads"):
        roughgas.run(DEMO, threads=0)


def test_an_argument_out_of_range_is_a_value_error_naming_it_and_its_range():
    for kwargs, key in [({"seed": -1}, "seed"), ({"seed": 2**64}, "seed"),
                        ({"seed": 1.5}, "seed"), ({"replicas": 0}, "replicas"),
                        ({"threads": -2}, "threads")]:
        with pytest.raises(ValueError) as e:
            roughgas.resolve(DEMO, **kwargs) if "threads" not in kwargs else \
                roughgas.run(DEMO, **kwargs)
        text = str(e.value)
        assert text.startswith(f"{key} = "), text
        assert f"<= {key} <=" in text, text
    # The largest seed is a seed.
    assert roughgas.resolve(DEMO, seed=2**64 - 1)["run"]["seed"] == 2**64 - 1


def test_theory_is_the_command_lines():
    for sets in ([], ["collision.r=0.5"], ["collision.r_t=0.2", "driving.translational=true"]):
        expected = json.loads(cli("theory", DEMO, *sets_args(sets)).stdout)
        got = roughgas.theory(DEMO, set=dict(s.split("=", 1) for s in sets))
        assert got == expected
    # Mean field: injection H_dr = f_dr T_dr balances dissipation ~ collision rate x T ~ T^(3/2),
    # so driving 4x harder (T_dr 4x) raises both temperatures by 4^(2/3) at fixed R.
    t1 = roughgas.theory(DEMO)["steady_state"]
    t4 = roughgas.theory(DEMO, set={"driving.rotational.T_dr": 4.0})["steady_state"]
    assert t4["R"] == pytest.approx(t1["R"], rel=1e-9)
    assert t4["T_tr"] == pytest.approx(4 ** (2 / 3) * t1["T_tr"], rel=1e-9)


def test_gil_is_released_while_simulating():
    gaps, done = [], threading.Event()
    box = {}

    def work():
        t0 = time.monotonic()
        box["res"] = roughgas.run(DEMO, set={**SMALL, "system.N": 512, "run.sample": 400},
                                  threads=1)
        box["wall"] = time.monotonic() - t0
        done.set()

    t = threading.Thread(target=work)
    t.start()
    last = time.monotonic()
    while not done.is_set():
        sum(range(1000))  # Python work on this thread
        now = time.monotonic()
        gaps.append(now - last)
        last = now
    t.join()
    assert box["wall"] > 0.3, "the run is too short to tell"
    # Holding the GIL, the run would stall this loop for its whole duration.
    assert max(gaps) < 0.25 * box["wall"], (max(gaps), box["wall"])


def test_ctrl_c_stops_a_run_and_the_next_run_works(tmp_path):
    long = {**SMALL, "system.N": 1024, "run.replicas": 2, "run.sample": 1e6}  # hours
    timer = threading.Timer(1.0, lambda: _thread.interrupt_main(signal.SIGINT))
    t0 = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        roughgas.run(DEMO, set=long, threads=2, out=tmp_path / "stopped")
    assert time.monotonic() - t0 < 10
    assert not (tmp_path / "stopped" / "summary.json").exists()
    # No stale stop flag: the next run finishes.
    res = roughgas.run(DEMO, set=SMALL, threads=1)
    assert res.summary["replicas"] == 4


def test_ctrl_c_in_a_script(tmp_path):
    code = ("import roughgas; print('start', flush=True); "
            f"roughgas.run({DEMO!r}, set={{'run.sample': 1e6, 'run.replicas': 2}}, threads=1)")
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=os.environ)
    assert p.stdout.readline().strip() == "start"
    time.sleep(1.0)
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=30)
    assert time.monotonic() - t0 < 10
    assert "KeyboardInterrupt" in err and p.returncode != 0


def test_sweep_writes_the_cli_sweep_folder(tmp_path):
    out = tmp_path / "sweep"
    sw = roughgas.sweep(DEMO, vary={"collision.r": [0.1, 0.5]}, set=SMALL, threads=2, out=out)
    assert len(sw) == 2
    # Values typed as the scene reads them (as table() has them); the texts as given.
    assert [p["collision.r"] for p, _ in sw.points] == [0.1, 0.5]
    assert [t["collision.r"] for t in sw.texts] == ["0.1", "0.5"]
    assert sw.points[1][1].scene["collision"]["r"] == 0.5
    for name in ("sweep.json", "sweep.csv", "r=0.1/summary.json", "r=0.5/summary.json"):
        assert (out / name).exists(), name
    table = sw.table()
    assert table[1]["collision.r"] == 0.5 and "R_error" in table[1]
    back = roughgas.load(out)
    assert [p for p, _ in back.points] == [p for p, _ in sw.points]
    assert back.points[1][1].summary == sw.points[1][1].summary
    # A point that the CLI's sweep would run gives the same numbers as the point here.
    one = roughgas.run(DEMO, set={**SMALL, "collision.r": 0.5}, threads=1)
    assert one.observables["R"]["value"] == sw.points[1][1].observables["R"]["value"]
    # Bad input at any point: nothing runs, nothing is written.
    with pytest.raises(ValueError, match="collision.r"):
        roughgas.sweep(DEMO, vary={"collision.r": [0.5, 2.0]}, set=SMALL, out=tmp_path / "bad")
    assert not (tmp_path / "bad").exists()


def test_structure_says_how_to_ask(small):
    if "structure" in small.summary:
        pytest.skip("this build writes structure observables; tested by the structure tests")
    with pytest.raises(ValueError, match="observe.structure"):
        small.structure()


def test_run_target_grows_the_ensemble_as_the_command_line_does(tmp_path):
    sets = {**SMALL, "run.replicas": 2, "run.max_replicas": 6, "run.target": ["T_tr=1e-9"]}
    grown = roughgas.run(DEMO, set=sets, threads=2)
    target = grown.summary["target"]
    assert target["stopped_by"] == "run.max_replicas = 6 reached"
    assert target["batches"][0] == 2 and target["batches"][-1] == 6
    assert len(grown.replicas) == 6
    # The same numbers as `roughgas run` with the same scene (replica k keeps its stream).
    cli = roughgas.run(DEMO, set=sets, threads=1, out=tmp_path / "cli")
    assert cli.summary["observables"]["T_tr"] == grown.summary["observables"]["T_tr"]
    assert (tmp_path / "cli" / "summary.json").exists()
