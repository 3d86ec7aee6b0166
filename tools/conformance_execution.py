#!/usr/bin/env python3
"""The execution half of tools/conformance: `shadelab shader-test` against
Mesa's `shader_runner`, file by file, on piglit's execution tests.

  tools/conformance execution [--out FILE] [--json FILE] [--set builtin|handwritten|all]
                              [--mesa-jobs N] [--limit N] [--mesa-store FILE [--mesa-only]]
  (also runnable alone: python3 tools/conformance_execution.py execution ...)

The sets:
  builtin      generated_tests/spec/glsl-1.{10,20,30}/execution/built-in-functions/{vs,fs}-*.shader_test
  handwritten  tests/spec/glsl-1.{10,20,30,40,50}/execution/**/*.shader_test with a
               vertex and/or fragment shader only (no geometry, tessellation or
               compute section)

Mesa: `shader_runner FILE -auto -fbo` with PIGLIT_PLATFORM=surfaceless_egl (llvmpipe),
one process per file as piglit runs it, --mesa-jobs at a time (default: the CPU
count, as piglit's runner does). shadelab: one `shadelab shader-test --json
--no-cache` process per set (a release build, built here with cargo).

Prints, and writes to --out as markdown: pass / fail / skip / crash for both,
the share of Mesa-passed files shadelab passes, every file Mesa passes that
shadelab does not with shadelab's message, the files shadelab passes that Mesa
does not (a wrong picture passing would show here), and the wall time of both.
"""

import argparse
import collections
import concurrent.futures
import datetime
import json
import os
import platform
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PIGLIT = Path("/usr/lib/x86_64-linux-gnu/piglit")
SHADER_RUNNER = PIGLIT / "bin/shader_runner"
OTHER_STAGES = re.compile(
    r"^\s*\[(geometry shader|tessellation|compute shader|vertex program|fragment program)",
    re.M,
)


def builtin_files():
    out = []
    for v in ("1.10", "1.20", "1.30"):
        d = PIGLIT / f"generated_tests/spec/glsl-{v}/execution/built-in-functions"
        out += sorted(p for p in d.glob("*.shader_test") if p.name.startswith(("vs-", "fs-")))
    return out


def handwritten_files():
    out = []
    for v in ("1.10", "1.20", "1.30", "1.40", "1.50"):
        d = PIGLIT / f"tests/spec/glsl-{v}/execution"
        for p in sorted(d.rglob("*.shader_test")):
            if not OTHER_STAGES.search(p.read_text(errors="replace")):
                out.append(p)
    return out


def shadelab_binary():
    subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return target / "release" / "shadelab"


PIGLIT_LINE = re.compile(r"PIGLIT: (\{.*\})")


def mesa_one(path):
    env = dict(os.environ, PIGLIT_PLATFORM="surfaceless_egl")
    try:
        p = subprocess.run(
            [str(SHADER_RUNNER), str(path), "-auto", "-fbo"],
            capture_output=True,
            text=True,
            timeout=60,
            env=env,
        )
    except subprocess.TimeoutExpired:
        return "crash", "timeout after 60 s"
    m = PIGLIT_LINE.search(p.stdout)
    if p.returncode < 0 or not m:
        return "crash", f"exit {p.returncode}: {(p.stderr or p.stdout).strip()[-200:]}"
    result = json.loads(m.group(1).replace("'", '"')).get("result", "crash")
    return result, ""


def run_mesa(files, jobs):
    t = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        results = list(pool.map(mesa_one, files))
    return results, time.monotonic() - t


def run_shadelab(binary, files):
    t = time.monotonic()
    p = subprocess.run(
        [str(binary), "shader-test", "--json", "--no-cache", *map(str, files)],
        capture_output=True,
        text=True,
    )
    took = time.monotonic() - t
    try:
        doc = json.loads(p.stdout)
    except json.JSONDecodeError:
        sys.exit(f"shadelab shader-test printed no JSON (exit {p.returncode}):\n{p.stderr[-2000:]}")
    by_file = {r["file"]: r for r in doc["results"]}
    return [by_file.get(str(f), {"result": "crash", "message": "missing from the JSON"}) for f in files], took


def first_line(message):
    for line in (message or "").splitlines():
        line = line.strip(" │┌─")
        if line:
            return line[:200]
    return ""


def cause(message):
    """A short cause for grouping: the message with numbers and names blurred."""
    line = first_line(message)
    line = re.sub(r"`[^`]*`", "`…`", line)
    line = re.sub(r"'[^']*'", "'…'", line)
    line = re.sub(r"\d+(\.\d+)?", "N", line)
    return line[:120]


def mesa_results(key, files, jobs, store):
    """Mesa's verdicts and wall time for `files`: measured, or read from
    `store` (a JSON file of earlier measurements, by set) when it has them."""
    saved = json.loads(Path(store).read_text()) if store and Path(store).exists() else {}
    names = [str(f) for f in files]
    if key in saved and saved[key]["files"] == names:
        return [tuple(r) for r in saved[key]["results"]], saved[key]["seconds"]
    results, seconds = run_mesa(files, jobs)
    if store:
        saved[key] = {"files": names, "results": results, "seconds": seconds, "jobs": jobs,
                      "date": str(datetime.date.today())}
        Path(store).write_text(json.dumps(saved))
    return results, seconds


def measure(name, files, binary, jobs, store):
    print(f"{name}: {len(files)} files; Mesa's shader_runner ...", file=sys.stderr)
    mesa, mesa_s = mesa_results(name, files, jobs, store)
    if binary is None:
        return None
    print(f"{name}: shadelab shader-test ...", file=sys.stderr)
    ours, ours_s = run_shadelab(binary, files)
    rows = []
    for f, (m, m_msg), o in zip(files, mesa, ours):
        rows.append(
            {
                "file": str(f.relative_to(PIGLIT)),
                "mesa": m,
                "mesa_message": m_msg,
                "shadelab": o["result"],
                "shadelab_message": o.get("message") or "",
                "shadelab_seconds": o.get("seconds", 0),
                "compiler": o.get("compiler"),
                "fallback_reason": o.get("fallback_reason") or "",
            }
        )
    return {"name": name, "rows": rows, "mesa_seconds": mesa_s, "shadelab_seconds": ours_s}


def section(s, jobs):
    rows = s["rows"]
    kinds = ["pass", "fail", "skip", "crash"]
    count = lambda who: collections.Counter(r[who] for r in rows)
    mesa, ours = count("mesa"), count("shadelab")
    mesa_pass = [r for r in rows if r["mesa"] == "pass"]
    both = sum(r["shadelab"] == "pass" for r in mesa_pass)
    share = 100.0 * both / len(mesa_pass) if mesa_pass else 0.0
    lines = [
        f"### {s['name']}: {len(rows)} files",
        "",
        "| | " + " | ".join(kinds) + " | wall time |",
        "|---|" + "---|" * (len(kinds) + 1),
        f"| Mesa `shader_runner -auto -fbo` (llvmpipe, one process per file, {jobs} at a time) | "
        + " | ".join(str(mesa[k]) for k in kinds)
        + f" | {s['mesa_seconds']:.1f} s |",
        "| `shadelab shader-test` (lavapipe, one process) | "
        + " | ".join(str(ours[k]) for k in kinds)
        + f" | {s['shadelab_seconds']:.1f} s |",
        "",
        f"Of the {len(mesa_pass)} files Mesa passes, shadelab passes **{both}** ({share:.1f} %).",
        "",
    ]
    passed = [r for r in rows if r["shadelab"] == "pass"]
    naga = sum(r.get("compiler") == "naga" for r in passed)
    glslang = [r for r in passed if r.get("compiler") == "glslang"]
    naga_share = 100.0 * naga / len(passed) if passed else 0.0
    lines.append(
        f"Of the {len(passed)} files shadelab passes, **{naga}** ({naga_share:.1f} %) were drawn "
        f"from naga's own SPIR-V and {len(glslang)} from glslang's, by cause:"
    )
    lines.append("")
    lines += [f"- {n} x {c}" for c, n in collections.Counter(cause(r["fallback_reason"]) for r in glslang).most_common()]
    lines.append("")
    silent = [r for r in rows if r["shadelab"] == "pass" and r["mesa"] != "pass"]
    lines.append(f"Files shadelab passes and Mesa does not: {len(silent)}.")
    lines += [f"- `{r['file']}`: Mesa {r['mesa']} {first_line(r['mesa_message'])}" for r in silent]
    lines.append("")
    missed = [r for r in mesa_pass if r["shadelab"] != "pass"]
    by_cause = collections.Counter(f"{r['shadelab']}: {cause(r['shadelab_message'])}" for r in missed)
    lines.append(f"Files Mesa passes and shadelab does not: {len(missed)}, by cause:")
    lines.append("")
    lines += [f"- {n} x {c}" for c, n in by_cause.most_common()]
    lines.append("")
    lines.append("<details><summary>every such file</summary>")
    lines.append("")
    lines += [f"- `{r['file']}` ({r['shadelab']}): {first_line(r['shadelab_message'])}" for r in missed]
    lines += ["", "</details>", ""]
    return lines


def execution(args):
    if not SHADER_RUNNER.exists():
        print(f"{SHADER_RUNNER} not found; run tools/setup --conformance", file=sys.stderr)
        return 2
    binary = None if args.mesa_only else (Path(args.shadelab) if args.shadelab else shadelab_binary())
    sets = []
    if args.set in ("builtin", "all"):
        sets.append(("Built-in function tests (GLSL 1.10, 1.20, 1.30; vs and fs)", builtin_files()))
    if args.set in ("handwritten", "all"):
        sets.append(("Hand-written execution tests (GLSL 1.10 to 1.50, vertex/fragment)", handwritten_files()))
    jobs = args.mesa_jobs or os.cpu_count()
    measured = [measure(n, f[: args.limit] if args.limit else f, binary, jobs, args.mesa_store) for n, f in sets]
    if args.mesa_only:
        return 0
    lines = [
        "## Execution tests",
        "",
        f"Measured {datetime.date.today()} on {platform.node()} ({os.cpu_count()} cores, "
        f"{platform.machine()}) by `tools/conformance execution`.",
        "",
    ]
    for s in measured:
        lines += section(s, jobs)
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        Path(args.out).write_text(text)
    if args.json:
        Path(args.json).write_text(json.dumps(measured, indent=1))
    return 0


def add_parser(sub):
    e = sub.add_parser("execution", help="shadelab shader-test against Mesa's shader_runner")
    e.add_argument("--out", help="write the markdown section to this file")
    e.add_argument("--json", help="write every row as JSON to this file")
    e.add_argument("--set", choices=["builtin", "handwritten", "all"], default="all")
    e.add_argument("--mesa-jobs", type=int, help="shader_runner processes at a time")
    e.add_argument("--limit", type=int, help="the first N files of each set only")
    e.add_argument("--mesa-store", help="a JSON file keeping Mesa's results: read when it has the set, else written")
    e.add_argument("--mesa-only", action="store_true", help="measure Mesa only (into --mesa-store)")
    e.add_argument("--shadelab", help="this shadelab binary instead of a release build made here")
    return e


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="what", required=True)
    add_parser(sub)
    args = ap.parse_args()
    return execution(args)


if __name__ == "__main__":
    sys.exit(main())
