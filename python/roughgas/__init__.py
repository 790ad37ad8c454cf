"""roughgas from Python: run scenes, read results, compute the mean-field theory.

    import roughgas
    res = roughgas.run("scenes/demo.toml", replicas=4, set={"run.sample": 200})
    res.observables["alpha_omega"]     # {'value': ..., 'error': ..., 'text': ..., 'method': ...}
    h = res.histogram("omega")         # h.edges, h.counts (numpy), h.density()
    pandas.DataFrame(res.replicas)     # one row per replica (the columns of replicas.csv)
    roughgas.theory("scenes/demo.toml", set={"collision.r": 0.5})["steady_state"]
    roughgas.load("runs/demo")         # a folder the command line wrote

A scene is a path to a TOML file or a dict in the scene file's own structure, e.g.
{"system": {"N": 256}, "collision": {"r": 0.5}, "driving": {"rotational": {"f_dr": 10}}}.
`set` takes {key: value} (or "KEY=VALUE" strings) exactly like the command line's --set.
Bad input raises ValueError with the command line's one-line message; Ctrl-C stops a run
within milliseconds (KeyboardInterrupt). The simulation runs with the GIL released.

Every result here is what the command line writes: .summary is summary.json, .replicas the
rows of replicas.csv, .histogram() the rows of histograms.csv (docs/contracts.md).
"""

from __future__ import annotations

import csv
import errno
import io
import json
import math
import os
import re
import stat
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

from . import _core

#: A scene: a path to a TOML file or a dict in the scene file's own structure.
Scene = Union[str, "os.PathLike[str]", Mapping[str, Any]]
#: Overrides: {key: value} or "KEY=VALUE" strings, as --set takes them.
Sets = Union[None, Mapping[str, Any], str, Iterable[str]]
PathLike = Union[str, "os.PathLike[str]"]

__all__ = ["run", "theory", "sweep", "load", "resolve", "Result", "Histogram", "SweepResult",
           "__version__"]
__version__ = _core.version


# ---- scenes and overrides -----------------------------------------------------------------

def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)  # round-trip text
    if isinstance(v, str):
        return json.dumps(v)  # a TOML basic string for ASCII (scenes are ASCII)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    if hasattr(v, "item"):  # numpy scalars
        return _toml_value(v.item())
    raise ValueError(f"scene value {v!r}: not a TOML value (bool, number, string, list, dict)")


def _toml_key(k):
    k = str(k)
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k)


def _to_toml(d, prefix=()):
    """A scene dict (nested like the TOML file) as TOML text."""
    lines, tables = [], []
    for k, v in d.items():
        if isinstance(v, dict):
            tables.append((k, v))
        else:
            lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
    out = []
    if prefix and (lines or not tables):
        out.append("[" + ".".join(_toml_key(p) for p in prefix) + "]")
    out += lines
    for k, v in tables:
        out.append(_to_toml(v, prefix + (k,)))
    return "\n".join(out)


def _missing(path: str, what: str) -> FileNotFoundError:
    return FileNotFoundError(errno.ENOENT, f"{what} {path}: no such file or directory", path)


def _scene_args(scene: Scene) -> Tuple[str, str, str]:
    """(path, toml, name) for _core: a file path, or a dict as TOML text."""
    if isinstance(scene, (str, os.PathLike)):
        path = os.fspath(scene)
        if not os.path.exists(path):
            raise _missing(path, "scene")
        return path, "", ""
    if isinstance(scene, dict):
        d = json.loads(json.dumps(scene, default=_plain))  # a copy, numpy scalars made plain
        # summary["scene"] can be passed back: its name and source are not scene keys, and
        # observe.skipped_histograms is derived.
        name = str(d.pop("name", "scene"))
        d.pop("source", None)
        if isinstance(d.get("observe"), dict):
            d["observe"].pop("skipped_histograms", None)
        return "", _to_toml(d), name
    raise ValueError(f"scene {scene!r}: expected a path to a scene file or a dict")


def _plain(v):
    if hasattr(v, "item"):
        return v.item()
    if hasattr(v, "tolist"):
        return v.tolist()
    raise TypeError(f"{v!r} is not a scene value")


def _sets(set):
    """--set strings from {key: value} or an iterable of "KEY=VALUE" strings."""
    if set is None:
        return []
    if isinstance(set, dict):
        # A str is passed as typed on the command line (a TOML value or a bare word).
        return [f"{k}={v if isinstance(v, str) else _toml_value(v)}" for k, v in set.items()]
    if isinstance(set, str):
        return [set]
    return [str(s) for s in set]


# ---- results ------------------------------------------------------------------------------

def _csv_rows(text: str) -> List[Dict[str, Any]]:
    """Rows of a roughgas CSV as dicts ('#' lines are its header comments), numbers parsed."""
    body = "\n".join(l for l in text.splitlines() if l and not l.startswith("#"))
    rows = []
    for r in csv.DictReader(io.StringIO(body)):
        rows.append({k: _number(v) for k, v in r.items()})
    return rows


def _number(s: str) -> Any:
    try:
        return int(s)
    except ValueError:
        pass
    try:
        return float(s)
    except ValueError:
        return s


def _numpy():
    try:
        import numpy
    except ImportError as e:  # e.g. a pyenv python3 without numpy: use Debian's /usr/bin/python3
        raise ImportError("roughgas histograms need numpy (Debian: apt install python3-numpy, "
                          "for /usr/bin/python3)") from e
    return numpy


class Histogram:
    """A merged histogram of one quantity over the replicas, as histograms.csv has it.

    x is (value - snapshot mean) / snapshot sigma. edges (bins + 1) and counts (bins) are numpy
    arrays; underflow and overflow count what fell outside [edges[0], edges[-1]]; total counts
    everything. density() is counts / (total * width), the density column of histograms.csv.
    """

    name: str
    edges: Any  # numpy.ndarray of float, bins + 1
    counts: Any  # numpy.ndarray of int64, bins
    underflow: int
    overflow: int
    total: int

    def __init__(self, name: str, rows: List[Dict[str, Any]]) -> None:
        np = _numpy()
        inner = [r for r in rows if not math.isinf(r["bin_lo"]) and not math.isinf(r["bin_hi"])]
        self.name = name
        self.edges = np.array([r["bin_lo"] for r in inner] + [inner[-1]["bin_hi"]], dtype=float)
        self.counts = np.array([r["count"] for r in inner], dtype=np.int64)
        self.underflow = int(sum(r["count"] for r in rows if math.isinf(r["bin_lo"])))
        self.overflow = int(sum(r["count"] for r in rows if math.isinf(r["bin_hi"])))
        self.total = int(self.counts.sum()) + self.underflow + self.overflow

    @property
    def centers(self) -> Any:
        """Bin centres (numpy)."""
        return 0.5 * (self.edges[:-1] + self.edges[1:])

    def density(self) -> Any:
        """Probability density per bin, counts / (total * bin width)."""
        np = _numpy()
        widths = np.diff(self.edges)
        return self.counts / (self.total * widths) if self.total else np.zeros_like(widths)

    def density_error(self) -> Any:
        """Poisson error of density(): density / sqrt(count) (0 for an empty bin)."""
        np = _numpy()
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.counts > 0, self.density() / np.sqrt(self.counts), 0.0)

    def __repr__(self) -> str:
        return (f"Histogram({self.name!r}, bins={len(self.counts)}, "
                f"range=[{self.edges[0]:g}, {self.edges[-1]:g}], total={self.total})")


class Result:
    """One run: what the command line writes into its folder, parsed.

    summary      summary.json as a dict (docs/contracts.md)
    observables  {name: {"value", "error", "text", "method"}} (error None where none can be
                 given); the PDG text carries the uncertainty, method says how it was obtained;
                 alpha_omega and alpha_v: "text" is value(statistical)(fit-range systematic),
                 e.g. "1.863(9)(450)", "error" the statistical error, "systematic" the
                 fit-range one, "text_statistical" the text with the first bracket only; and
                 "chi2_lambda", "ndf" and "p_value_toys" of their fit
    replicas     one dict per replica (the columns of replicas.csv): pandas.DataFrame(r.replicas)
    histogram(n) the merged histogram "omega" or "v" (Histogram)
    timeseries   every replica's sampling instants: {column: numpy array} over the rows of
                 timeseries.csv (pandas.DataFrame(r.timeseries) makes the table)
    fits         the distribution fits {"omega": {...}, "v": {...}}
    theory       the mean-field reference of summary.json
    scene        the resolved scene (every default filled in): can be passed back to run()
    dir          the folder it was written to or read from (None for a run without out=)
    """

    summary: Dict[str, Any]
    dir: Optional[str]

    def __init__(self, summary: Dict[str, Any], replicas_csv: Optional[str],
                 histograms_csv: Optional[str], timeseries_csv: Optional[str] = None,
                 dir: Optional[str] = None) -> None:
        self.summary = summary
        self.dir = dir
        self._replicas_csv = replicas_csv
        self._histograms_csv = histograms_csv
        self._timeseries_csv = timeseries_csv
        self._histograms = None

    @property
    def observables(self) -> Dict[str, Dict[str, Any]]:
        out = {}
        for k, o in self.summary["observables"].items():
            # A fitted exponent's text carries both errors, value(statistical)(fit-range
            # systematic), as summary.json's text_with_systematic; the one-error text is
            # text_statistical, and systematic the second bracket's number.
            both = o.get("text_with_systematic")
            out[k] = {"value": o.get("value"), "error": o.get("error"),
                      "text": both or o.get("text"), "method": o.get("method")}
            if both:
                out[k].update(text_statistical=o.get("text"),
                              systematic=o.get("systematic_fit_range"))
        # A fitted exponent carries the goodness of fit of the fit it comes from.
        for name, f in self.summary.get("fits", {}).items():
            key, fit = "alpha_" + name, f.get("default", {})
            if key in out and fit.get("converged") and fit.get("ndf"):
                out[key].update(chi2_lambda=fit.get("chi2_lambda"), ndf=fit.get("ndf"),
                                p_value_toys=fit.get("p_value_toys"))
        return out

    @property
    def scene(self) -> Dict[str, Any]:
        return self.summary["scene"]

    @property
    def fits(self) -> Dict[str, Any]:
        return self.summary.get("fits", {})

    @property
    def theory(self) -> Optional[Dict[str, Any]]:
        return self.summary.get("theory")

    @property
    def steady_state(self) -> Optional[Dict[str, Any]]:
        return self.summary.get("steady_state")

    @property
    def replicas(self) -> List[Dict[str, Any]]:
        if self._replicas_csv is None:
            raise ValueError(f"{self.dir}: no replicas.csv")
        return _csv_rows(self._replicas_csv)

    @property
    def timeseries(self) -> Dict[str, Any]:
        """{column: numpy array} of timeseries.csv: one entry per (replica, sampling instant)."""
        if self._timeseries_csv is None:
            raise FileNotFoundError(errno.ENOENT, f"{self.dir}: no timeseries.csv",
                                    os.path.join(self.dir or "", "timeseries.csv"))
        np = _numpy()
        rows = _csv_rows(self._timeseries_csv)
        columns = list(rows[0]) if rows else []
        out = {}
        for c in columns:
            values = [r[c] for r in rows]
            if all(isinstance(v, int) for v in values):
                out[c] = np.array(values, dtype=np.int64)
            elif all(isinstance(v, (int, float)) for v in values):
                out[c] = np.array(values, dtype=float)
            else:
                out[c] = np.array(values, dtype=object)
        return out

    @property
    def histograms(self) -> List[str]:
        """The names of the histograms this run has ("omega", "v")."""
        return list(self._histogram_rows())

    def _histogram_rows(self):
        if self._histograms is None:
            rows = {}
            if self._histograms_csv is not None:
                for r in _csv_rows(self._histograms_csv):
                    rows.setdefault(r["quantity"], []).append(r)
            self._histograms = rows
        return self._histograms

    def histogram(self, name: str) -> Histogram:
        rows = self._histogram_rows()
        if name not in rows:
            asked = self.scene.get("observe", {}).get("histograms", [])
            raise ValueError(f"histogram {name!r}: this run has {sorted(rows) or 'none'} "
                             f"(observe.histograms = {asked})")
        return Histogram(name, rows[name])

    def structure(self, name: Optional[str] = None) -> Dict[str, Any]:
        """Structure observables as numpy arrays (observe.structure = true).

        Reads summary.json's "structure" block: {name: {column: [numbers]}}; with a name, that
        entry's columns as numpy arrays.
        """
        block = self.summary.get("structure")
        if not block:
            raise ValueError("this run has no structure observables (set observe.structure = "
                             "true)")
        np = _numpy()

        def arrays(entry):
            if isinstance(entry, dict):
                return {k: np.asarray(v) if isinstance(v, list) else v for k, v in entry.items()}
            return np.asarray(entry) if isinstance(entry, list) else entry

        if name is None:
            return {k: arrays(v) for k, v in block.items()}
        if name not in block:
            raise ValueError(f"structure {name!r}: this run has {sorted(block)}")
        return arrays(block[name])

    def __getitem__(self, key: str) -> Dict[str, Any]:
        """res["T_tr"] is res.observables["T_tr"]."""
        return self.observables[key]

    def __repr__(self) -> str:
        heads = [f"{k} = {o['text']}" for k, o in self.observables.items()
                 if k in ("T_tr", "T_rot", "R", "alpha_omega", "alpha_v")]
        return (f"<roughgas.Result {self.scene.get('name', '?')}: {self.summary.get('replicas')} "
                f"replicas; " + ", ".join(heads) + ">")


def _result_from_core(d, out):
    return Result(json.loads(d["summary"]), d["replicas_csv"], d["histograms_csv"],
                  d["timeseries_csv"], dir=out)


# ---- the commands -------------------------------------------------------------------------

def run(scene: Scene, replicas: Optional[int] = None, threads: Optional[int] = None,
        seed: Optional[int] = None, set: Sets = None, out: Optional[PathLike] = None,
        replace: bool = False) -> Result:
    """Runs a scene (a path or a dict) like `roughgas run`; returns a Result.

    replicas, seed: override run.replicas and run.seed (as --replicas/--seed); threads: worker
    threads (None: all cores; results are bit-identical for any count); set: {key: value} as
    --set; out: a folder to write exactly what `roughgas run --out` writes (None: nothing is
    written); replace: as --replace, an earlier run in out is removed first.
    """
    path, toml, name = _scene_args(scene)
    d = _core.run(path, toml, name, _sets(set), replicas, seed, threads,
                  os.fspath(out) if out is not None else "", bool(replace))
    return _result_from_core(d, os.fspath(out) if out is not None else None)


def resolve(scene: Scene, set: Sets = None, replicas: Optional[int] = None,
            seed: Optional[int] = None) -> Dict[str, Any]:
    """The resolved scene (every default filled in, as summary.json's "scene"), without running.
    Raises ValueError for bad input."""
    path, toml, name = _scene_args(scene)
    return json.loads(_core.resolve(path, toml, name, _sets(set), replicas, seed))


def theory(scene: Scene, set: Sets = None) -> Dict[str, Any]:
    """The mean-field theory of a scene, as `roughgas theory SCENE --set ...` prints it:
    {"coefficients", "steady_state", "cooling", ...}."""
    path, toml, name = _scene_args(scene)
    return json.loads(_core.theory(path, toml, name, _sets(set)))


class SweepResult:
    """A sweep: .points is a list of (values, Result), values {key: value} in run order, each
    value a number (int or float), a bool or a string as the scene key reads it, like table();
    .texts the values as given (sweep.json's "point"); .summary is sweep.json's dict when
    written to a folder; .table() is one record per point (the varied keys, then value and
    error of every observable, a fitted exponent's systematic too) for pandas.DataFrame."""

    points: List[Tuple[Dict[str, Any], Result]]
    texts: List[Dict[str, str]]
    vary: Any
    summary: Optional[Dict[str, Any]]
    dir: Optional[str]

    def __init__(self, points: List[Tuple[Dict[str, str], Result]], vary: Any,
                 summary: Optional[Dict[str, Any]] = None, dir: Optional[str] = None) -> None:
        self.texts = [dict(p) for p, _ in points]
        self.points = [({k: _typed(v) for k, v in p.items()}, r) for p, r in points]
        self.vary = vary
        self.summary = summary
        self.dir = dir

    def table(self) -> List[Dict[str, Any]]:
        rows = []
        for values, res in self.points:
            row = dict(values)
            for k, o in res.observables.items():
                row[k] = o["value"]
                row[k + "_error"] = o["error"]
                if "systematic" in o:  # a fitted exponent: both errors, as sweep.csv has them
                    row[k + "_systematic"] = o["systematic"]
            rows.append(row)
        return rows

    def __len__(self) -> int:
        return len(self.points)

    def __repr__(self) -> str:
        return f"<roughgas.SweepResult {len(self.points)} points over {self.vary}>"


def _typed(v: Any) -> Any:
    """A sweep value as the scene reads it: "0.5" -> 0.5, "4" -> 4, "true" -> True."""
    if not isinstance(v, str):
        return v
    if v in ("true", "false"):
        return v == "true"
    n = _number(v)
    if isinstance(n, str) and len(v) >= 2 and v[0] == v[-1] == '"':
        return v[1:-1]
    return n


def _value_text(v: Any) -> str:
    return v if isinstance(v, str) else _toml_value(v)


def sweep(scene: Scene, vary: Union[Mapping[Any, Sequence[Any]], Sequence[Tuple[Any, Sequence[Any]]]],
          replicas: Optional[int] = None, threads: Optional[int] = None,
          seed: Optional[int] = None, set: Sets = None, out: Optional[PathLike] = None,
          replace: bool = False) -> SweepResult:
    """Runs a scene at every point of a grid, like `roughgas sweep`.

    vary: {key: [values]} (several keys: a grid, the first slowest), or a list of
    (key, values) pairs; a key may be a tuple of keys varied together, its values tuples
    (e.g. {("driving.rotational.f_dr", "driving.rotational.T_dr"): [(10, 10), (100, 1)]}).
    Every point is validated before any runs. With out, each point goes into its folder, named
    by its values as `roughgas sweep` names them (out/r=0.1, ...), and
    sweep.json, sweep.csv and the sweep report are written as `roughgas sweep --out` does.
    """
    axes = []
    for key, values in (vary.items() if isinstance(vary, dict) else vary):
        keys = list(key) if isinstance(key, (tuple, list)) else [str(key)]
        tuples = []
        for v in values:
            t = list(v) if isinstance(v, (tuple, list)) and len(keys) > 1 else [v]
            if len(t) != len(keys):
                raise ValueError(f"vary {','.join(keys)}: value {v!r} needs {len(keys)} parts")
            tuples.append([_value_text(x) for x in t])
        if not tuples:
            raise ValueError(f"vary {','.join(keys)} has no values")
        axes.append((keys, tuples))
    if not axes:
        raise ValueError("sweep needs vary={key: [values]}")
    points = [[]]
    for keys, tuples in axes:
        points = [p + list(zip(keys, t)) for p in points for t in tuples]
    base = _sets(set)
    path, toml, name = _scene_args(scene)
    for p in points:  # bad input anywhere: nothing runs
        _core.resolve(path, toml, name, base + [f"{k}={v}" for k, v in p], replicas, seed)
    names = _core.point_directories([[f"{k}={v}" for k, v in p] for p in points])
    folder = None
    if out is not None:
        out = os.fspath(out)
        folder = _core.SweepFolder(out, path, bool(replace))
    results = []
    try:
        for k, p in enumerate(points):
            pdir = None if out is None else os.path.join(out, names[k])
            d = _core.run(path, toml, name, base + [f"{a}={v}" for a, v in p], replicas, seed,
                          threads, pdir or "", False)
            results.append((dict(p), _result_from_core(d, pdir), d["summary"]))
        summary = None
        if out is not None:
            _core.write_sweep(out, path, [keys for keys, _ in axes],
                              [(list(p.items()), names[k], s)
                               for k, (p, _, s) in enumerate(results)])
            summary = json.loads(_read(os.path.join(out, "sweep.json")))
    finally:
        if folder is not None:
            folder.release()
    return SweepResult([(p, r) for p, r, _ in results], [keys for keys, _ in axes], summary, out)


def _read(path: "os.PathLike[str] | str", limit: int = 1 << 30) -> str:
    """A file of a results folder (untrusted: docs/untrusted-input.md): opened without blocking
    and read only when it is a regular file (a FIFO or device would hang or never end), at
    most `limit` bytes. Raises ValueError naming the path otherwise."""
    path = os.fspath(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as e:
        raise ValueError(f"cannot read {path}: {e.strerror}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise ValueError(f"cannot read {path}: not a regular file")
        if st.st_size > limit:
            raise ValueError(f"cannot read {path}: {st.st_size} bytes, above the {limit} read")
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=True) as f:
            fd = -1
            data = f.read(st.st_size)
    finally:
        if fd >= 0:
            os.close(fd)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ValueError(f"cannot read {path}: not UTF-8 ({e.reason})") from None


def load(dir: PathLike) -> Union[Result, SweepResult]:
    """Reads a results folder the command line (or run(out=...)) wrote: a run folder (its
    summary.json, replicas.csv, histograms.csv, timeseries.csv) gives a Result, a sweep folder
    (sweep.json) a SweepResult."""
    dir = os.fspath(dir)
    if not os.path.isdir(dir):
        raise _missing(dir, "load")
    if os.path.exists(os.path.join(dir, "sweep.json")):
        sw = json.loads(_read(os.path.join(dir, "sweep.json")))
        points = []
        for p in sw["points"]:
            pdir = os.path.join(dir, p["directory"])
            if os.path.exists(os.path.join(pdir, "summary.json")):
                res = load(pdir)
            else:  # the point's numbers are in sweep.json as well
                res = Result({k: v for k, v in p.items() if k not in ("point", "directory")},
                             None, None, None, dir=pdir)
            points.append((dict(p.get("point", {})), res))
        return SweepResult(points, sw.get("vary"), sw, dir)
    summary_path = os.path.join(dir, "summary.json")
    if not os.path.exists(summary_path):
        hint = ""
        if os.path.exists(os.path.join(dir, "replicas.bin")):
            hint = f" (`roughgas report {dir}` completes it from replicas.bin)"
        raise FileNotFoundError(errno.ENOENT,
                                f"load {dir}: no summary.json or sweep.json there{hint}",
                                summary_path)
    text = _read(summary_path)
    _core.check_summary(text, summary_path)

    def opt(name):
        p = os.path.join(dir, name)
        return _read(p) if os.path.exists(p) else None

    return Result(json.loads(text), opt("replicas.csv"), opt("histograms.csv"),
                  opt("timeseries.csv"), dir=dir)
