"""The report page: one self-contained HTML file (inline CSS, figures as
embedded PNG data, no script, no external address), so it opens offline.

Sections, in order: the verdict with its reasons and the advice; Table I
(parameters with standard deviations, residual statistics); Table II with a
comparison; the cross-validation with one; the figures of
:mod:`conica.report.figures` (the uncertainty with its table by region and
by ring, the extrapolated region hatched); the frames (with the rejected
ones and why). The pieces (:func:`page_start`, :func:`verdict_box`,
:func:`camera_sections`, :func:`page_end`) also build a rig's page
(:mod:`conica.report.rig_page`), one camera's sections per camera.
"""

from __future__ import annotations

import datetime
import html
from typing import List, Optional

import numpy as np

from .. import __version__
from ..bow import target_bow_text
from ..calib.result import CalibrationResult
from ..correction_field import closed_form_line, field_text, is_control_value
from ..covered import COVERED_PX
from . import figures
from .assess import REGIONS, RINGS, Assessment, assess

__all__ = ["report_html", "page_start", "verdict_box", "camera_sections", "page_end", "table", "img",
           "escape", "cross_validation_section"]

_CSS = """
body{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em;color:#222}
h1{font-size:1.5em} h2{font-size:1.2em;border-bottom:1px solid #ccc;margin-top:1.6em}
.verdict{padding:.8em 1em;border-radius:6px;margin:1em 0}
.good{background:#e3f4e1;border:2px solid #3c9a3c} .care{background:#fff4d6;border:2px solid #d9a400}
.poor{background:#fde2e0;border:2px solid #c0392b}
.verdict b{font-size:1.3em}
table{border-collapse:collapse;margin:.5em 0;font-size:.9em}
td,th{border:1px solid #ccc;padding:2px 8px;text-align:right} th{background:#f2f2f2}
td.l,th.l{text-align:left}
img{max-width:100%;display:block;margin:.5em 0}
.rej{color:#c0392b}
"""


def escape(x) -> str:
    """``x`` as HTML text."""
    return html.escape(str(x))




def _h(level: int, text: str) -> str:
    return f"<h{level}>{text}</h{level}>"


def table(header: List[str], rows: List[List[str]], left: int = 1) -> str:
    head = "".join(f"<th class='l'>{escape(h)}</th>" if i < left else f"<th>{escape(h)}</th>"
                   for i, h in enumerate(header))
    body = "".join("<tr>" + "".join((f"<td class='l'>{c}</td>" if i < left else f"<td>{c}</td>")
                                    for i, c in enumerate(r)) + "</tr>" for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _bow_rows(result: CalibrationResult) -> List[List[str]]:
    """Table I's rows on the board's bow (conica.calib.output.bow_line says the same on the console)."""
    if result.bow is None:
        return [["board", escape(f"held flat: {result.bow_held}")]] if result.bow_held else []
    rows = [["board bow (b_x, b_y)", target_bow_text(result.board, result.bow, result.bow_covariance, "&plusmn;")]]
    if result.bow_effect is not None:
        rows.append(["bow's effect on the projection, covered region (px)",
                     f"median {result.bow_effect['median_px']:.3f}, 95 % {result.bow_effect['p95_px']:.3f}"])
    return rows


def _table_one(result: CalibrationResult, level: int) -> str:
    cam = result.camera
    rows = []
    for name, value in cam.params_dict().items():
        if is_control_value(name):
            continue
        sd = "fixed" if name in result.fixed else (f"{result.stddev[name]:.4g}" if name in result.stddev else "-")
        rows.append([escape(name), f"{value:.6f}", sd])
    if field_text(cam):
        rows.append([escape(field_text(cam)), "", ""])
    if result.closed_form_difference is not None:
        rows.append([escape(closed_form_line(result.closed_form_difference)), "", ""])
    params = table(["parameter", "value", "std. dev."], rows)
    stats = table(["", "value"], [
        ["sigma_x (px)", f"{result.sigma_px[0]:.4f}"], ["sigma_y (px)", f"{result.sigma_px[1]:.4f}"],
        ["RMS (px)", f"{result.rms_px:.4f}"], ["frames used", f"{result.frames_used} of {result.frames_total}"],
        ["corners used", str(result.corners_used)],
        ["outlier corners",
         f"{result.outliers['corners']} (threshold {float(result.outliers['threshold_px']):.2f} px)"],
        ["solve (s)", f"{result.solve_s:.3f}"], *_bow_rows(result)])
    note = "" if result.stddev else f"<p>No standard deviations: {escape(result.covariance_message)}</p>"
    return _h(level, f"Table I: {escape(cam.model)}, {cam.size[0]} x {cam.size[1]} px") + f"{params}{stats}{note}"


def _table_two(rows, level: int) -> str:
    def num(x, fmt="{:.4f}"):
        return "-" if x is None else fmt.format(x)

    out = []
    for r in rows:
        if "error" in r:
            out.append([escape(r["model"]), str(r["n_params"]), f"failed: {escape(r['error'])}", "", "", "", "", ""])
            continue
        out.append([escape(r["model"]), str(r["n_params"]), num(r["sigma_px"][0]), num(r["sigma_px"][1]),
                    num(r["rms_px"]), num(r.get("cv_rms_px")), num(r.get("cv_median_px")), num(r["solve_s"], "{:.3f}")])
    return (_h(level, "Table II: models on the same corners")
            + table(["model", "n", "sigma_x", "sigma_y", "RMS", "cv RMS", "cv median", "solve (s)"], out))


def _num(x, fmt="{:.3f}") -> str:
    return "-" if x is None or not np.isfinite(x) else fmt.format(x)


def cross_validation_section(doc: dict, level: int = 2) -> str:
    """The cross-validation of ``doc`` (cross_validation.json's content) as a heading, its groups and a table."""
    groups = "; ".join(f"{escape(g['name'])}: {len(g['frames'])} frames" for g in doc["groups"])
    rows = []
    for row in doc["models"]:
        if "error" in row:
            rows.append([escape(row["model"]), "", f"failed: {escape(row['error'])}"] + [""] * 7)
            continue
        for p in row["pairs"]:
            c, i = p["covered"], p["image"]
            within = ["-", "-"] if c["within"] is None else [f"{100 * c['within'][str(k)]:.1f} %" for k in (1, 2)]
            rows.append([escape(row["model"]), f"{escape(p['a'])} / {escape(p['b'])}", _num(c["median_px"]),
                         _num(c["p95_px"]), _num(c["median_uncertainty_px"]), _num(c["ratio"], "{:.2f}"), *within,
                         _num(i["median_px"]), _num(i["p95_px"])])
    best = "" if doc["best"] is None else (f"<p>Lowest covered difference: <b>{escape(doc['best']['model'])}</b> "
                                           f"({doc['best']['median_covered_px']:.3f} px).</p>")
    return (_h(level, f"Cross-validation ({escape(doc['split'])})")
            + f"<p>Groups calibrated each by itself: {groups}. The "
            "projection difference at infinity after the best rotation, fitted over the covered region (grid pixels "
            f"within {doc['covered_px']:g} px of corners used by both), against the combined projection uncertainty "
            "of the two (worst direction). With corner noise alone the median ratio is 1 or less and at least 39 % "
            "(86 %) of the covered area is within 1x (2x) the uncertainty.</p>"
            + table(["model", "groups", "covered median (px)", "covered p95 (px)", "median uncertainty (px)",
                      "ratio", "within 1x", "within 2x", "image median (px)", "image p95 (px)"], rows, left=2) + best)


def _rings(rings) -> str:
    return table(["ring", "covered median uncertainty (px)", "covered share", "extrapolated median uncertainty (px)"],
                  [[name, _num(rings[name]["covered_px"]), _num(100 * rings[name]["covered_fraction"], "{:.0f} %"),
                    _num(rings[name]["extrapolated_px"])] for name, _, _ in RINGS])


def _frames(result: CalibrationResult) -> str:
    rows = []
    for f in result.frames:
        cls = "" if f.status == "used" else " class='rej'"
        rms = f"{f.rms_px:.3f}" if f.status == "used" else "-"
        rows.append([f"<span{cls}>{escape(f.name)}</span>", str(f.corners), str(f.inliers), rms,
                     f"<span{cls}>{escape(f.status)}</span>"])
    rejected = [f for f in result.frames if f.status != "used"]
    lead = (f"<p class='rej'>{len(rejected)} frames rejected: "
            + "; ".join(f"{escape(f.name)}: {escape(f.status)}" for f in rejected) + "</p>") if rejected else ""
    return lead + table(["frame", "corners", "used", "RMS (px)", "status"], rows)


def img(uri: str, alt: str) -> str:
    """An embedded figure."""
    return f"<img src='{uri}' alt='{escape(alt)}'>"


def page_start(title: str, heading: str) -> str:
    """The page's head (title, inline CSS) and its first heading."""
    return (f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>{escape(title)}: conica report</title>"
            f"<style>{_CSS}</style></head><body>\n<h1>{escape(heading)}</h1>")


def verdict_box(verdict: str, reasons: List[str], advice: List[str], ident: str = "verdict") -> str:
    """The coloured verdict with its reasons and the advice (element id ``ident``)."""
    css = {"good": "good", "usable with care": "care", "poor": "poor"}[verdict]
    return (f"<div class='verdict {css}' id='{escape(ident)}'><b>Verdict: {escape(verdict)}</b><ul>"
            + "".join(f"<li>{escape(r)}</li>" for r in reasons) + "</ul><b>Advice</b><ul>"
            + "".join(f"<li>{escape(x)}</li>" for x in advice) + "</ul></div>")


def camera_sections(result: CalibrationResult, a: Assessment, level: int = 2) -> List[str]:
    """One camera's sections after its verdict, Table I to the frames, headings at ``level``."""
    parts = [_table_one(result, level)]
    if result.comparison:
        parts.append(_table_two(result.comparison, level))
    if result.cross_validation:
        parts.append(cross_validation_section(result.cross_validation, level))
    parts += [_h(level, "Residuals over the image"), img(figures.residual_vectors(result), "residual vectors"),
              _h(level, "Residual distribution"), img(figures.residual_histograms(result), "residual histograms"),
              _h(level, "Coverage"), img(figures.coverage(result, a.region_corners, REGIONS), "coverage"),
              _h(level, "Projection uncertainty")]
    if a.umap is not None:
        corners = np.array([(r[2], r[3]) for r in result.residuals if r[6] == "inlier"]).reshape(-1, 2)
        parts.append("<p>The standard deviation, in the worst direction, of where a point at infinity projects, "
                     f"from corner noise of {a.umap.sigma_px:.3f} px per axis (estimated from the residuals), "
                     "propagated through the solve with the camera frame tied to the boards (mrcal's mean-frames; "
                     "docs/calibration.md). Right: the intrinsics' covariance alone. White contours at 0.1, 0.2, "
                     "0.5, 1, 2 and 5 px; cyan dots: the corners used; hatched beyond the cyan line: "
                     f"extrapolated, farther than {COVERED_PX:g} px from every corner used.</p>"
                     "<p><b>It describes the corner noise only</b>, not the model's or the board's errors: on a real "
                     "fisheye set two calibrations from the first and second halves of its frames differed by 3.5 "
                     "times their combined uncertainty (docs/results.md). Treat it as a lower bound, and check "
                     "yours the same way: <code>conica calibrate ... --cross-validate</code> calibrates two halves "
                     "of your frames and compares them.</p>")
        parts.append(img(figures.uncertainty(a.umap, result.camera.size, corners, a.covered),
                          "projection uncertainty"))
        parts.append("<p>By ring (distance from the image centre in thirds of the largest with a ray), over the "
                     "covered region and the extrapolated rest:</p>" + _rings(a.ring_uncertainty))
        parts.append(table(["region", "corners", "median uncertainty (px)"],
                           [[n, str(a.region_corners[n]), "-" if not np.isfinite(a.region_uncertainty_px[n])
                             else f"{a.region_uncertainty_px[n]:.3f}"] for row in REGIONS for n in row]))
    else:
        parts.append(f"<p>Not available: {escape(a.uncertainty_message)}</p>")
    parts += [_h(level, "Field of view and projection surface"),
              img(figures.field_of_view_fig(result), "field of view"),
              _h(level, "Board poses"), img(figures.target_poses(result), "board poses"),
              _h(level, "Frames"), img(figures.frame_errors(result), "per-frame errors"), _frames(result)]
    return parts


def page_end() -> str:
    """The page's footer: the version and time that wrote it."""
    stamp = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    return f"<p><small>conica {escape(__version__)}, {stamp}</small></p></body></html>"


def report_html(result: CalibrationResult, title: str = "calibration", a: Optional[Assessment] = None) -> str:
    """The report of ``result`` as one HTML text (module text); ``a`` reuses an :func:`assess`."""
    a = assess(result) if a is None else a
    parts = [page_start(title, f"Calibration report: {title}"), verdict_box(a.verdict, a.reasons, a.advice),
             *camera_sections(result, a), page_end()]
    return "\n".join(parts) + "\n"
