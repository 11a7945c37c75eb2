"""The "Camera models" section of docs/benchmarks.md: runs bench_models (the
portable build, and bench_models_native where it was built) and
bench_models_python.py, and writes their tables with the targets of issue 2.

    python benchmarks/run_models.py --build-dir BUILD_DIR --output FILE

run_all.py calls it so; it writes the section body (Markdown) to FILE.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import subprocess
import sys
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import bench_models_python as peers

# Google Benchmark settings: each benchmark is repeated and its median reported.
REPETITIONS = 5
MIN_TIME_S = 0.1
OPERATIONS = ("project", "project_jacobians", "unproject")
OPERATION_LABELS = {"project": "project", "project_jacobians": "project + Jacobians", "unproject": "unproject"}


@dataclasses.dataclass(frozen=True)
class Target:
    model: str
    operation: str
    max_ns_per_point: float


# Issue 2, "Speed": the C++ targets on this machine, judged on the portable build.
CPP_TARGETS = [Target("eucm", "project", 5.0), Target("eucm", "unproject", 10.0)]

Timings = Dict[Tuple[str, str], float]  # (operation, model) -> ns per point


@dataclasses.dataclass
class CppRun:
    timings: Timings  # also ("large_project", model), ("batch_project/ISA", model), ("large_project/ISA", model)
    models: List[str]  # in registry order
    context: Dict[str, str]
    memory_floors: Dict[str, float]  # "project" / "unproject" -> ns per point
    isas: List[str]  # the batch API's instruction sets timed (batch_OPERATION/ISA/MODEL), narrowest first


def run_cpp(executable: Path) -> CppRun:
    cmd = [str(executable), "--benchmark_format=json", f"--benchmark_repetitions={REPETITIONS}",
           f"--benchmark_min_time={MIN_TIME_S}", "--benchmark_report_aggregates_only=true"]
    print(f"run_models: {' '.join(cmd)}", flush=True)
    result = subprocess.run(cmd, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"{executable} exited with status {result.returncode}: {result.stderr.strip()}")
    report = json.loads(result.stdout)
    timings: Timings = {}
    models: List[str] = []
    floors: Dict[str, float] = {}
    isas: List[str] = []
    for b in report["benchmarks"]:
        if b.get("aggregate_name") != "median":
            continue
        parts = [p for p in b["run_name"].split("/") if p != "real_time"]  # large_* and memory_floor/* add it
        if parts[0] == "memory_floor":
            floors[parts[1]] = float(b["ns_per_point"])
            continue
        # OPERATION/MODEL, or OPERATION/ISA/MODEL (batch_*, and large_* with a narrower ISA forced)
        operation, name = "/".join(parts[:-1]), parts[-1]
        timings[(operation, name)] = float(b["ns_per_point"])
        if name not in models:
            models.append(name)
        if len(parts) == 3 and parts[1] not in isas:
            isas.append(parts[1])
    if not timings:
        raise RuntimeError(f"{executable} reported no median timings")
    return CppRun(timings, models, report["context"], floors, isas)


def ns(value: Optional[float]) -> str:
    return "—" if value is None else f"{value:.1f}" if value >= 10 else f"{value:.2f}"


def verdict(ok: Optional[bool]) -> str:
    return "" if ok is None else ("**PASS**" if ok else "**FAIL**")


def cpp_tables(portable: CppRun, native: Optional[CppRun]) -> List[str]:
    ctx = portable.context
    lines = [
        "### C++ (Google Benchmark)",
        "",
        f"`benchmarks/bench_models.cpp`: each model over a batch of {ctx.get('conica_batch_size', '?')} "
        "pixels drawn uniformly over a real calibration's image (the cameras and their sources are in the "
        "source), and points at random depths on their rays; outputs written to arrays as the Python "
        f"binding writes them. CPU time in ns per point, median of {REPETITIONS} repetitions; one thread.",
        "",
        f"- compiler: {ctx.get('conica_compiler', '?')}, Eigen {ctx.get('conica_eigen', '?')}, "
        f"build type {ctx.get('conica_build_type', '?')}",
        f"- portable build (`bench_models`): `{ctx.get('conica_cxx_flags', '?')}`",
    ]
    if native:
        lines.append(f"- native build (`bench_models_native`): `{native.context.get('conica_cxx_flags', '?')}`")
    lines.append(f"- Google Benchmark {ctx.get('conica_benchmark_library', '?')} (its library reports a "
                 f"{ctx.get('library_build_type', '?')} build; the timed loop is compiled here), "
                 f"{ctx.get('mhz_per_cpu', '?')} MHz per CPU as it reads it")
    lines.append("")

    header = ["model"] + [OPERATION_LABELS[o] for o in OPERATIONS]
    if native:
        header += [f"{OPERATION_LABELS[o]} (native)" for o in OPERATIONS]
    lines += ["| " + " | ".join(header) + " |", "|---" + "|---:" * (len(header) - 1) + "|"]
    for model in portable.models:
        cells = [f"`{model}`"] + [ns(portable.timings.get((o, model))) for o in OPERATIONS]
        if native:
            cells += [ns(native.timings.get((o, model))) for o in OPERATIONS]
        lines.append("| " + " | ".join(cells) + " |")

    lines += ["", "Targets (issue 2), on the portable build:", "",
              "| target | measured | result |", "|---|---:|---|"]
    for t in CPP_TARGETS:
        measured = portable.timings.get((t.operation, t.model))
        ok = None if measured is None else measured < t.max_ns_per_point
        lines.append(f"| `{t.model}` {OPERATION_LABELS[t.operation]} < {t.max_ns_per_point:g} ns/point "
                     f"| {ns(measured)} ns | {verdict(ok) or 'not measured'} |")
    return lines + batch_table(portable)


def cpu_flags() -> str:
    """The vector instruction sets /proc/cpuinfo lists (empty where it does not exist)."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return ""
    flags = set()
    for line in text.splitlines():
        if line.startswith(("flags", "Features")):
            flags.update(line.split(":", 1)[1].split())
    wanted = [f for f in sorted(flags) if f.startswith(("avx", "fma", "sse4", "bmi2", "asimd", "neon", "sve"))]
    return " ".join(wanted)


def batch_table(portable: CppRun) -> List[str]:
    """The batch API (conica/batch.hpp) per model, operation and instruction set, beside the memory floor."""
    ctx = portable.context
    isas = portable.isas
    lines = ["", "#### The batch API per instruction set", "",
             f"`batch_OPERATION/ISA/MODEL` in bench_models.cpp: `conica::project_batch` / `unproject_batch` over "
             f"the same {ctx.get('conica_batch_size', '?')} points on one thread, each instruction set forced "
             "by `conica::set_batch_isa`; every model but `eucm_spline` has vector kernels both ways (the "
             "iterative unprojections of UCM-D, pinhole and KB4 their Newton solves lane by lane); `eucm_spline` "
             "runs the scalar model's code under any ISA. The large-batch "
             "columns are wall time over "
             f"{int(ctx.get('conica_large_batch_size', '0')):,} points on {ctx.get('conica_threads', '?')} "
             "threads, as Python calls it, beside the memory floor of that batch (below).",
             "",
             f"- CPU vector features: {cpu_flags() or 'unknown'}; the batch calls' default here: "
             f"{ctx.get('conica_batch_isa', '?')}",
             ""]
    header = ["model"] + [f"{op} {isa}" for op in ("project", "unproject") for isa in isas]
    header += [f"large {op} {isa}" for op in ("project", "unproject") for isa in isas if isa != "scalar"]
    lines += ["| " + " | ".join(header) + " |", "|---" + "|---:" * (len(header) - 1) + "|"]
    default = ctx.get("conica_batch_isa")
    for model in portable.models:
        cells = [f"`{model}`"] + [ns(portable.timings.get((f"batch_{op}/{isa}", model)))
                                  for op in ("project", "unproject") for isa in isas]
        for op in ("project", "unproject"):
            for isa in isas:
                if isa == "scalar":
                    continue
                key = f"large_{op}" if isa == default else f"large_{op}/{isa}"
                cells.append(ns(portable.timings.get((key, model))))
        lines.append("| " + " | ".join(cells) + " |")
    floors = portable.memory_floors
    lines += ["", f"Memory floor of the large batch (EUCM's; below): project {ns(floors.get('project'))}, "
              f"unproject {ns(floors.get('unproject'))} ns per point. A model without kernels would have "
              "one large-batch cell per operation, under the default ISA, since every ISA runs the same scalar loop.",
              "",
              "KB4's and FOV's kernels are not bit for bit the scalar model's: their angle comes from a vector atan2 "
              "(a degree-10 polynomial after range reduction; within 4.4e-16 rad, 2 ulps, of std::atan2 over 4e7 "
              "random arguments) and their unprojections take sin and cos from vector Taylor polynomials. Measured "
              "against the scalar model over 2e6 random points (or pixels) on each of the five test cameras of each "
              "model, AVX2 and AVX-512 alike: pixels within 1.1e-15 (max(fu, fv) + |u|) per coordinate (6.8e-13 px; "
              "5.5e-12 px at u = 15700 px of FOV w = 0.1), FOV's unit rays within 4.4e-16, KB4's within 2.2e-16 "
              "(its theta is the scalar model's bit for bit; a quarter of those pixels within 1e-6 of the rim "
              "theta_d_max); 0.3 to 11 % of KB4 and FOV pixels, 14 to 27 % of FOV rays and 21 to 27 % of KB4's "
              "valid rays differ at all. The stated and tested bounds "
              "(`kProjectTolerance`, `kUnprojectTolerance` in conica/batch/dispatch.hpp; cpp/tests/batch_test.cpp, "
              "tests/batch_bounds.py) are 1e-14 (max(fu, fv) + |u|) px, 4e-15 (FOV) and 2e-15 (KB4). The valid "
              "flags are the scalar model's exactly: a lane whose vector angle lies within 1e-14 rad of a validity "
              "limit (KB4's theta_max, FOV's pi) is projected again by the scalar model, the near-axis series are "
              "the scalar model's, bit for bit, and KB4's unprojection decides validity by the scalar model's own "
              "solve. UCM-D's and pinhole's unprojections are bit for bit (2e6 pixels on each of their six and "
              "eight test cameras: no bit differs)."]
    return lines


def python_tables(rows: List[peers.Row], portable: CppRun, n_points: int) -> List[str]:
    v = peers.versions()
    lines = [
        "### Python batch calls against peers",
        "",
        f"`benchmarks/bench_models_python.py`: {n_points:,} points per camera (the cameras above, except "
        "`ds`: neither pycolmap nor OpenCV has Double Sphere), in front of the camera within "
        f"{peers.np.degrees(peers.MAX_RAY_ANGLE_RAD):.0f}° of the axis and with pixels inside the image; "
        f"wall time in ns per point, median of {peers.REPEATS} calls after a warm-up, all in one process. "
        "conica's times are the public API (`cam.project`, `cam.unproject`), output allocation included; "
        "conica splits batches this large across the cores, while pycolmap's and OpenCV's calls use one "
        "thread, so \"conica, one core\" gives the same call in chunks of "
        f"{peers.ONE_CORE_CHUNK} points (below the size at which it starts threads) where a target is set.",
        "",
        f"- Python {v['python']}, numpy {v['numpy']}, OpenCV {v['opencv']} (opencv-contrib-python-headless), "
        f"pycolmap {v['pycolmap']}, conica {v['conica']} (its `_core` as built by `pip install .`)",
        "",
        "| model | operation | conica | conica, one core | C++ loop | C++ loop, large batch | peer | peer "
        "| peer / conica | peer / conica, one core | max difference | target | result |",
        "|---|---|---:|---:|---:|---:|---|---:|---:|---:|---:|---|---|",
    ]
    for r in rows:
        cpp_op = "project_jacobians" if r.operation == "project + Jacobians" else r.operation
        large = portable.timings.get(("large_" + cpp_op + (f"/{r.isa}" if r.isa else ""), r.model))
        target = "" if r.target_speedup is None else f"≥ {r.target_speedup:g}x"
        diff = f"{r.max_difference:.1e} {r.unit}" + ("" if r.agrees else " (differs)")
        one_core = "" if r.conica_one_core_ns is None else ns(r.conica_one_core_ns)
        one_core_speedup = "" if r.conica_one_core_ns is None else f"{r.peer_ns / r.conica_one_core_ns:.2f}x"
        lines.append(
            f"| `{r.model}` | {r.operation}{f' ({r.isa} forced)' if r.isa else ''} | {ns(r.conica_ns)} | {one_core} "
            f"| {ns(portable.timings.get((cpp_op, r.model)))} | {ns(large)} "
            f"| {r.peer} | {ns(r.peer_ns)} | {r.speedup:.2f}x | {one_core_speedup} | {diff} | {target} "
            f"| {verdict(r.passed)} |")
    lines += [
        "",
        "- \"peer / conica\" above 1 means conica is faster. A row counts only where the outputs agree "
        f"(pixels within {peers.PIXEL_TOLERANCE:g} px, rays within {peers.RAY_TOLERANCE_RAD:g} rad); "
        "a target row that differs fails.",
        "- \"C++ loop\" is the Google Benchmark time of the same model and operation (portable build, "
        f"{portable.context.get('conica_batch_size', '?')} points in cache, one thread); \"C++ loop, large "
        f"batch\" is the batch API the binding calls (`conica/batch.hpp`) over "
        f"{int(portable.context.get('conica_large_batch_size', '0')):,} points on "
        f"{portable.context.get('conica_threads', '?')} threads as Python runs it, in wall time. Where "
        "conica's Python time is far above the first, the time goes to memory, not to the model.",
        "- conica's batch calls of every model but `eucm_spline` "
        "run vector kernels (`conica/batch.hpp`: AVX-512, AVX2 or NEON, the widest the CPU has; bit for bit the "
        "scalar model's results but for KB4's and FOV's, within the bounds above, cpp/tests/batch_test.cpp "
        "and tests/test_batch_kernels.py); so does \"C++ loop, large batch\". \"C++ loop\" is the scalar "
        "model's own loop. Rows marked \"(avx2 forced)\" are the same calls with "
        "`conica._core.set_batch_isa(\"avx2\")`, what an AVX2-only x86 machine runs; \"(scalar forced)\" "
        "with `\"scalar\"`, what a CPU with neither AVX2 nor NEON runs.",
        "- OpenCV's `projectPoints` functions compute their Jacobian (2n x 15 to 18) whenever they are "
        "called from Python; conica's project and project + Jacobians are both timed against that call.",
        "- pycolmap's `cam_from_img` and OpenCV's `undistortPoints` return (x/z, y/z), conica unit rays; "
        "they are compared as rays, and the conversion is not timed.",
        "- \"converged\" passes OpenCV criteria of 1e-10 px or 100 iterations, conica's own tolerance; "
        "OpenCV's pinhole default of 5 iterations is faster and stops short, as its difference shows. "
        "`cv2.fisheye.undistortPoints` converges with its default (10 iterations or 1e-8).",
    ]
    return lines + eucm_target_table(rows, portable)


def eucm_target_table(rows: List[peers.Row], portable: CppRun) -> List[str]:
    """What the 4x target against pycolmap asks, set against the memory floor:
    the wall time of moving a call's bytes with its threads and no arithmetic."""
    lines = ["", "#### The EUCM target and the memory floor", "",
             "| operation | pycolmap | pycolmap / 4 (the target) | conica | C++ loop, large batch "
             "| memory floor | pycolmap / memory floor |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        if r.target_speedup is None:
            continue
        floor = portable.memory_floors.get(r.operation)
        best = "—" if floor is None else f"{r.peer_ns / floor:.2f}x"
        large = portable.timings.get(("large_" + r.operation + (f"/{r.isa}" if r.isa else ""), r.model))
        label = r.operation + (f" ({r.isa} forced)" if r.isa else "")
        lines.append(f"| {label} | {ns(r.peer_ns)} | {ns(r.peer_ns / r.target_speedup)} | {ns(r.conica_ns)} "
                     f"| {ns(large)} | {ns(floor)} | {best} |")
    lines += [
        "",
        "- The memory floor (`memory_floor/*` in bench_models.cpp) reads each call's input and writes its "
        "outputs (project: 3 doubles in, 2 doubles and a bool out per point; unproject: 2 in, 3 and a bool "
        "out) over the same batch on the same threads, with no arithmetic: what moving those bytes through "
        "the caches costs here. An implementation whose arithmetic cost nothing would reach it, so "
        "\"pycolmap / memory floor\" bounds the speed-up any such call can show on this machine. It is "
        "measured in the same `make bench` run as the Python table, by the C++ program just before it.",
    ]
    return lines


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description="Write the 'Camera models' section of docs/benchmarks.md.")
    parser.add_argument("--build-dir", type=Path, required=True,
                        help="CMake build configured with -DCONICA_BUILD_BENCHMARKS=ON")
    parser.add_argument("--output", type=Path, required=True, help="file to write the section body to")
    parser.add_argument("--points", type=int, default=peers.N_POINTS, help="points per camera in Python")
    args = parser.parse_args(argv)

    portable_exe = args.build_dir / "benchmarks" / "bench_models"
    native_exe = args.build_dir / "benchmarks" / "bench_models_native"
    if not portable_exe.is_file():
        print(f"run_models: {portable_exe} not found; build the benchmarks with "
              f"cmake -DCONICA_BUILD_BENCHMARKS=ON (make bench)", file=sys.stderr)
        return 1
    try:
        portable = run_cpp(portable_exe)
        native = run_cpp(native_exe) if native_exe.is_file() else None
    except (RuntimeError, json.JSONDecodeError, KeyError) as e:
        print(f"run_models: {e}", file=sys.stderr)
        return 1
    print("run_models: Python comparisons", flush=True)
    rows = peers.measure(args.points)

    lines = cpp_tables(portable, native) + [""] + python_tables(rows, portable, args.points)
    args.output.write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
