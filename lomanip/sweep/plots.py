"""A study's figures and summary, from its table alone (``results.parquet``, and ``spec.yaml`` for the defaults).

Per variant, side by side: the map over two parameters of a chosen metric (the runs that stood), the runs that fell
(crosses) or raised (question marks), and the envelope's boundary (the 0.5 level of stood = 1 / fell = 0); over one
parameter, the metric against it. The summary gives, per variant, the success rate and, per parameter, the largest
value up to which every run stood.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from lomanip.config.schema import ConfigError  # noqa: E402
from lomanip.outputs import replace_file  # noqa: E402
from lomanip.sweep.runs import load_spec  # noqa: E402
from lomanip.sweep.table import FIGURE, SPEC, SUMMARY, check_study_folder, read_table, split_columns  # noqa: E402


def _spec(out: Path):
    path = out / SPEC
    return load_spec(path) if path.is_file() else None


def unordered_of(spec) -> tuple[str, ...]:
    """The spec's parameters marked ``ordered: false`` (none without a spec)."""
    if spec is None:
        return ()
    return tuple(p.name for p in spec.grid + spec.random.parameters if not p.ordered)


def study_summary(out: str | Path) -> list[str]:
    """The summary lines of the study folder ``out`` (its table and spec, whose plot.x and plot.y give the
    boundary)."""
    spec = _spec(Path(out))
    x, y = (spec.plot.x, spec.plot.y) if spec else ("", "")
    return summary_lines(read_table(out), unordered_of(spec), x, y)


def parameters_of(frame) -> list[str]:
    """The parameter columns: between ``variant`` and ``seed``."""
    return split_columns(frame.columns)[0]


def _fell(frame):
    """The ``fell`` column as plain booleans (a run that raised has no fall: False here; select on ``error``)."""
    return frame["fell"].fillna(False).astype(bool)


def stands_up_to(sub, name: str) -> float | None:
    """The largest value v of parameter ``name`` such that every run of ``sub`` with ``name`` <= v stood (runs that
    raised do not count); None when it already falls at the smallest value."""
    ok = sub[sub["error"] == ""]
    best = None
    for v in sorted(ok[name].unique()):
        if _fell(ok[ok[name] <= v]).any():
            break
        best = float(v)
    return best


def largest_standing(sub, x: str, y: str) -> dict[float, float | None]:
    """For each value of ``x``, the largest value of ``y`` at which a run of ``sub`` stood (None: none stood): the
    envelope's boundary in numbers."""
    ok = sub[(sub["error"] == "") & ~_fell(sub)]
    return {float(v): (float(ok[ok[x] == v][y].max()) if (ok[x] == v).any() else None)
            for v in sorted(sub[x].unique())}


def summary_lines(frame, unordered=(), x: str = "", y: str = "") -> list[str]:
    """One line per variant; ``unordered``: parameters without a "harder" end (no "stood up to" for them); with
    ``x`` and ``y``, also the largest ``y`` it stood at for each ``x`` (``largest_standing``)."""
    params = [p for p in parameters_of(frame) if p not in unordered]
    lines = []
    for variant in frame["variant"].unique():
        sub = frame[frame["variant"] == variant]
        errors = int((sub["error"] != "").sum())
        valid = sub[sub["error"] == ""]
        if valid.empty:
            lines.append(f"{variant}: all {errors} runs raised (see the table's error column)")
            continue
        stood = int((~_fell(valid)).sum())
        text = f"{variant}: stood in {stood} of {len(valid)} runs ({100 * stood / len(valid):.0f} %)"
        if errors:
            text += f", {errors} raised"
        limits = []
        for p in params:
            v = stands_up_to(sub, p)
            limits.append(f"{p} <= {v:g}" if v is not None else f"{p}: none (it fell at the smallest)")
        if stood == 0:
            text += "; it fell in every run"
        elif limits:
            text += "; every run stood up to " + ", ".join(limits)
        if x and y and y not in unordered and 0 < stood and sub[x].nunique() <= 12:
            best = largest_standing(sub, x, y)
            text += f"; the largest {y} it stood at, by {x}: " + ", ".join(
                f"{k:g}: {'-' if v is None else f'{v:g}'}" for k, v in best.items())
        lines.append(text)
    return lines


def _grid(sub, x: str, y: str, values: str):
    xs, ys = np.sort(sub[x].unique()), np.sort(sub[y].unique())
    m = np.full((ys.size, xs.size), np.nan)
    for _, r in sub.iterrows():
        m[np.searchsorted(ys, r[y]), np.searchsorted(xs, r[x])] = r[values]
    return xs, ys, m


def plot_sweep(out: str | Path, x: str = "", y: str = "", metric: str = "", path: str | Path | None = None) -> Path:
    """The study's figure (default ``<out>/sweep.png``) and ``<out>/summary.txt``; returns the figure's path.
    ``x``, ``y``, ``metric`` default to the spec's ``plot`` section (x: the first parameter, y: the second). ``out``
    must be a study's folder (``lomanip.sweep.table.check_study_folder``): nothing is drawn into another."""
    out = Path(out)
    if out.exists():
        check_study_folder(out, "")
    frame = read_table(out)
    if frame.empty:
        raise ConfigError(f"{out}: the table has no finished run yet")
    spec = _spec(out)
    params = parameters_of(frame)
    given = {"x": bool(x), "y": bool(y), "metric": bool(metric)}  # the others come from the spec's plot section
    x = x or (spec.plot.x if spec and spec.plot.x else params[0])
    others = [p for p in params if p != x]
    y = y if y else (spec.plot.y if spec and spec.plot.y and spec.plot.y != x else (others[0] if others else ""))
    metric = metric or (spec.plot.metric if spec and spec.plot.metric else "")

    def source(what: str) -> str:  # what the user gave, or the spec's plot section (edited since the table)
        return f"--{what}" if given[what] else f"{out / SPEC}: plot.{what}"

    for name, what in ((x, "x"), (y, "y")):
        if name and name not in params:
            raise ConfigError(f"{source(what)} {name}: not a parameter of this study's table ({params})")
    if y == x:
        raise ConfigError(f"--y {y}: the same parameter as --x (leave --y out for a line over {x})")
    metrics = split_columns(frame.columns)[1]
    if metric and metric not in metrics:
        raise ConfigError(f"{source('metric')} {metric}: not a metric of the table ({metrics})")
    units = {p.name: p.unit for p in (spec.grid + spec.random.parameters)} if spec else {}
    label = {n: f"{n} [{units[n]}]" if units.get(n) else n for n in params}
    variants = list(frame["variant"].unique())
    fig, axes = plt.subplots(1, len(variants), figsize=(4.4 * len(variants) + 1.2, 4.0), squeeze=False,
                             sharex=True, sharey=True)
    stood_all = frame[(frame["error"] == "") & ~_fell(frame)]
    norm = None
    if metric and not stood_all.empty and np.isfinite(stood_all[metric]).any():
        finite = stood_all[metric][np.isfinite(stood_all[metric])]
        norm = matplotlib.colors.Normalize(float(finite.min()), float(finite.max()))
    image = None
    for ax, variant in zip(axes[0], variants):
        sub = frame[frame["variant"] == variant]
        ok = sub[sub["error"] == ""].sort_values(x)
        fell = _fell(ok)
        if y:
            full = len(sub) == sub[x].nunique() * sub[y].nunique()
            if metric and norm is not None:
                shown = ok[~fell]
                if full:
                    xs, ys, m = _grid(sub.assign(_m=np.where(_fell(sub) | (sub["error"] != ""), np.nan,
                                                              sub[metric])), x, y, "_m")
                    image = ax.pcolormesh(xs, ys, m, norm=norm, cmap="viridis", shading="nearest")
                else:
                    image = ax.scatter(shown[x], shown[y], c=shown[metric], norm=norm, cmap="viridis", s=60)
            ax.scatter(ok[~fell][x], ok[~fell][y], facecolors="none", edgecolors="w" if metric else "tab:green",
                       s=30, label="stood")
            ax.scatter(ok[fell][x], ok[fell][y], marker="x", color="tab:red", s=60, label="fell")
            bad = sub[sub["error"] != ""]
            for _, r in bad.iterrows():
                ax.annotate("?", (r[x], r[y]), ha="center", va="center", color="tab:orange", fontsize=14)
            # the envelope: where stood (1) and fell (0) meet
            if len(ok) >= 3 and fell.any() and (~fell).any():
                s = (~fell).astype(float)
                if full and not len(ok) < len(sub):
                    xs, ys, m = _grid(ok.assign(_s=s), x, y, "_s")
                    if xs.size > 1 and ys.size > 1:
                        ax.contour(xs, ys, m, levels=[0.5], colors="k", linewidths=1.5)
                else:
                    try:
                        ax.tricontour(ok[x], ok[y], s, levels=[0.5], colors="k", linewidths=1.5)
                    except (ValueError, RuntimeError):
                        pass  # too few or collinear points for a boundary
            ax.set_ylabel(label[y])
        else:
            if metric:
                ax.plot(ok[~fell][x], ok[~fell][metric], "o-", label="stood")
                ax.set_ylabel(metric)
            else:
                ax.plot(ok[~fell][x], np.ones(int((~fell).sum())), "o", color="tab:green", label="stood")
            ax.plot(ok[fell][x], np.zeros(int(fell.sum())) if not metric else np.full(int(fell.sum()), np.nan), "x",
                    color="tab:red", label="fell")
            for v in ok[fell][x]:
                ax.axvline(v, color="tab:red", alpha=0.3)
        n_ok = len(ok)
        ax.set_title(f"{variant}: stood {int((~fell).sum())}/{n_ok}")
        ax.set_xlabel(label[x])
        ax.grid(alpha=0.3)
    if image is not None:
        fig.colorbar(image, ax=list(axes[0]), label=f"{metric} (runs that stood)")
    axes[0][0].legend(loc="upper left", bbox_to_anchor=(0.0, -0.14), ncol=2, fontsize=8, frameon=False)
    if spec and spec.description:
        fig.suptitle(spec.description, fontsize=10)
    try:
        target = replace_file(lambda p: fig.savefig(p, dpi=110, bbox_inches="tight"), Path(path) if path else
                              out / FIGURE)
    finally:
        plt.close(fig)
    lines = study_summary(out)
    replace_file(lambda p: p.write_text("\n".join(lines) + "\n", encoding="utf-8"), out / SUMMARY)
    return target
