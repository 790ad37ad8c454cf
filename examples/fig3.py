#!/usr/bin/env python3
"""Fig. 3 of the paper from Python: the distributions of the spin omega and of the velocity
components v (each scaled by its snapshot's mean and sigma), log scale, with the fitted
generalized normal A exp(-B |x|^alpha), the Gaussian (Maxwellian), and unit-variance
generalized normals with the paper's exponents (alpha_omega = 1.92, alpha_v = 1.41) for
comparison. Under each distribution a residual panel: the data over the fit's mean density
in each bin, with 68% Poisson bars; dotted lines mark the window the fit used.

    /usr/bin/python3 examples/fig3.py                     # scenes/paper-fig3.toml
    /usr/bin/python3 examples/fig3.py --quick             # N = 1024, 8 replicas
    /usr/bin/python3 examples/fig3.py --from runs/fig3    # a folder `roughgas run` wrote

(with PYTHONPATH=build/python before `cmake --install`). Writes fig3.png (--png PATH).

Cost, measured 2026-12-20 with --threads 2: --quick simulates 3.0 million collisions and takes
3.6 CPU-seconds in all (imports 0.7, simulation 1.4, analysis and figure the rest); its wall
time was 10-19 s while other builds loaded the two cores (not measured on idle cores). The
full scene is 16 replicas of N = 11025, 220 million collisions: at --quick's 2.1 million
collisions per CPU-second, about 105 CPU-seconds of simulation.
"""
import argparse
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # headless: writes a file, opens no window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import roughgas  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
PAPER_ALPHA = {"omega": (1.92, 0.06), "v": (1.41, 0.06)}  # the paper's fitted exponents


def unit_variance_gn(x, alpha):
    """The generalized normal of exponent alpha with mean 0 and variance 1."""
    s = math.sqrt(math.gamma(1 / alpha) / math.gamma(3 / alpha))
    return alpha / (2 * s * math.gamma(1 / alpha)) * np.exp(-(np.abs(x) / s) ** alpha)


def panel(ax, rax, res, name, title, symbol):
    h = res.histogram(name)
    x, d, c = h.centers, h.density(), h.counts
    keep = c > 0
    # 68% Poisson intervals (Gehrels 1986, eqs. 7 and 14, S = 1): asymmetric, so a
    # single-count tail bin shows its lower error too (count 1: 0.17 .. 3.3).
    n = np.where(keep, c, 1).astype(float)
    lo = n * (1 - 1 / (9 * n) - 1 / (3 * np.sqrt(n))) ** 3
    hi = n + np.sqrt(n + 0.75) + 1.0
    ax.errorbar(x[keep], d[keep], yerr=[(d * (1 - lo / n))[keep], (d * (hi / n - 1))[keep]],
                fmt="o", ms=2.5, lw=0.8, color="C0",
                label=f"simulation ({h.total:,} samples; 68% Poisson bars)")
    xx = np.linspace(h.edges[0], h.edges[-1], 801)
    fit = res.fits.get(name, {}).get("default", {})  # summary.json's fits.<name>.default
    alpha = res.observables.get("alpha_" + name)
    if fit.get("converged"):
        # Both errors, value(statistical)(fit-range systematic): the second is often the larger.
        a_text = f"{alpha['text']}" if alpha else f"{fit['alpha']:.3f}"
        if alpha and "systematic" in alpha:
            a_text += " (stat.)(fit range)"

        def model(t):
            return fit["A"] * np.exp(-fit["B"] * np.abs(t) ** fit["alpha"])
        window = max(abs(fit["range"][0]), abs(fit["range"][1]))
        ax.plot(xx, model(xx), "--", color="C3", lw=1.5,
                label=f"fit over |x| ≤ {window:g}σ, α = {a_text}")
        # The fit's mean density over each bin (Simpson's rule on the bin), so the residuals
        # compare counts with expected counts rather than with the density at the centre.
        e = np.asarray(h.edges, dtype=float)
        mid = 0.5 * (e[:-1] + e[1:])
        expected = (model(e[:-1]) + 4 * model(mid) + model(e[1:])) / 6
        ok = keep & (expected * h.total * np.diff(e) >= 0.5)
        r = d / np.where(expected > 0, expected, np.inf)
        rax.errorbar(x[ok], r[ok], yerr=[(r * (1 - lo / n))[ok], (r * (hi / n - 1))[ok]],
                     fmt="o", ms=2, lw=0.7, color="C0")
        for a in (ax, rax):
            for xv in (fit["range"][0], fit["range"][1]):
                a.axvline(xv, ls=":", color="C3", lw=1.2)
    rax.axhline(1.0, color="k", lw=0.8)
    rax.set_ylim(0.5, 2.5)
    pa, pe = PAPER_ALPHA[name]
    ax.plot(xx, unit_variance_gn(xx, pa), ":", color="C2", lw=1.5,
            label=f"paper, α = {pa:.2f}({round(pe * 100)})")
    ax.plot(xx, np.exp(-0.5 * xx**2) / math.sqrt(2 * math.pi), "-", color="k", lw=0.8,
            label="Gaussian (Maxwellian)")
    ax.set_yscale("log")
    ax.set_ylim(max(1e-7, 0.3 * d[keep].min()), 2.0)
    seen = x[keep]
    ax.set_xlim(seen.min() - 0.5, seen.max() + 0.5)
    rax.set_xlabel(f"$({symbol} - \\langle {symbol} \\rangle)/\\sigma$")
    ax.set_ylabel("probability density")
    rax.set_ylabel("data / fit")
    ax.set_title(title)
    ax.legend(loc="lower center", ncol=1, fontsize=7, frameon=True)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--scene", default=os.path.join(HERE, "..", "scenes", "paper-fig3.toml"))
    p.add_argument("--quick", action="store_true",
                   help="N = 1024, 8 replicas, shorter sampling (seconds, not minutes)")
    p.add_argument("--from", dest="from_dir", help="plot a results folder instead of running")
    p.add_argument("--threads", type=int)
    p.add_argument("--png", default="fig3.png")
    a = p.parse_args(argv)

    if a.from_dir:
        res = roughgas.load(a.from_dir)
    else:
        quick = {"system.N": 1024, "run.replicas": 8, "run.equilibrate": 200,
                 "run.sample": 500, "run.samples": 100} if a.quick else {}
        res = roughgas.run(a.scene, threads=a.threads, set=quick)
    names = [n for n in ("omega", "v") if n in res.histograms]
    if not names:
        sys.exit("fig3: this run has no histograms (observe.histograms = ['omega', 'v'])")
    fig, axes = plt.subplots(2, len(names), figsize=(5.2 * len(names), 7.0), squeeze=False,
                             sharex="col", gridspec_kw={"height_ratios": [3, 1]})
    titles = {"omega": ("(a) spin $\\omega_z$", "\\omega"), "v": ("(b) velocity components", "v")}
    for k, n in enumerate(names):
        panel(axes[0][k], axes[1][k], res, n, *titles[n])
    sc = res.scene
    fig.suptitle(f"{sc.get('name', '')}: N = {sc['system']['N']}, r = {sc['collision']['r']}, "
                 f"$r_t$ = {sc['collision']['r_t']}, {res.summary['replicas']} replicas "
                 f"(roughgas {roughgas.__version__})", fontsize=9)
    fig.tight_layout(rect=(0, 0.1, 1, 1))  # room below the axes for the legends
    fig.savefig(a.png, dpi=150)
    for n in names:
        print(f"alpha_{n} = {res.observables['alpha_' + n]['text']}  "
              f"({res.observables['alpha_' + n]['method']})")
    print(f"wrote {a.png}")


if __name__ == "__main__":
    main()
