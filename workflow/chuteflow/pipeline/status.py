"""`python -m chuteflow status [RESULTS ...]`: every DEM run of a results folder (and of
its named presets below it), done, running, stopped or failed, with its progress, rate
and time left, read from the simulate logs and the run files the pipeline writes.

A run is *done* when its run file exists; *running* when its log moved within
`stale_seconds` (the progress lines come every simulate.progress_seconds); *failed* when
its log ends in an error; else *stopped* (killed, or the machine went away: rerun with
`snakemake --rerun-incomplete`, which resumes from the run's checkpoint).
"""
from __future__ import annotations

import re
import time
from dataclasses import dataclass
from pathlib import Path

PROGRESS = re.compile(
    r"\[simulate (?P<scene>\S+)\] travel\s+(?P<travel>[\d.]+)/(?P<goal>[\d.]+) d\s+"
    r"\(\s*(?P<pct>[\d.]+)%\), flux (?P<flux>[\d.]+), steady (?P<steady>yes @[\d.]+ d|no), "
    r"(?P<rate>[\d,]+) steps/s.*?~(?P<left>[\d,]+) s left")
FAILURE = ("Traceback", "Error", "JAMMED", "refusing", "exceeds the guard", "left the channel")


@dataclass
class RunStatus:
    results: str
    scene: str
    state: str
    percent: float | None = None
    travel: str = ""
    steady: str = ""
    rate: str = ""
    left_seconds: float | None = None
    log_age_seconds: float | None = None
    message: str = ""


def _last_match(lines: list[str]):
    for line in reversed(lines):
        m = PROGRESS.search(line)
        if m:
            return m
    return None


def run_status(log: Path, results: Path, now: float, stale_seconds: float) -> RunStatus:
    scene = log.stem
    text = log.read_text(errors="replace").splitlines()
    age = now - log.stat().st_mtime
    m = _last_match(text)
    st = RunStatus(str(results), scene, "stopped", log_age_seconds=age)
    if m:
        st.percent = float(m["pct"])
        st.travel = f"{float(m['travel']):.1f}/{float(m['goal']):.0f} d"
        st.steady = m["steady"]
        st.rate = f"{m['rate']} steps/s"
        st.left_seconds = float(m["left"].replace(",", ""))
    tail = [ln for ln in text[-5:] if ln.strip()]
    if (results / "runs" / f"{scene}.nc").exists():
        st.state, st.percent, st.left_seconds = "done", 100.0, 0.0
        done = [ln for ln in text if "] done:" in ln]
        st.message = done[-1].split("] ", 1)[-1][:80] if done else ""
    elif any(any(w in ln for w in FAILURE) for ln in tail):
        st.state = "failed"
        st.message = tail[-1].strip()[:100]
    elif age < stale_seconds:
        st.state = "running"
    return st


def collect(roots: list[Path], stale_seconds: float = 120.0, now: float | None = None) -> list[RunStatus]:
    """The status of every simulate log below each results root (results/ and its named
    presets results/<run_name>/)."""
    now = time.time() if now is None else now
    out = []
    for root in roots:
        for log in sorted(root.glob("**/logs/simulate/*.log")):
            results = log.parent.parent.parent
            out.append(run_status(log, results, now, stale_seconds))
    return out


def _fmt_seconds(s: float | None) -> str:
    if s is None:
        return ""
    s = int(round(s))
    return f"{s // 3600}h{(s % 3600) // 60:02d}m" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"


def table(rows: list[RunStatus]) -> str:
    if not rows:
        return "no DEM runs found (no logs/simulate/*.log below the folders given)\n"
    head = "| results | scene | state | progress | travel | steady | rate | time left | log age | note |"
    lines = [head, "|" + "---|" * 10]
    for r in rows:
        pct = "" if r.percent is None else f"{r.percent:.0f}%"
        left = _fmt_seconds(r.left_seconds) if r.state == "running" else ""
        lines.append(f"| {r.results} | {r.scene} | {r.state} | {pct} | {r.travel} | {r.steady} "
                     f"| {r.rate} | {left} | {_fmt_seconds(r.log_age_seconds)} | {r.message} |")
    counts = {}
    for r in rows:
        counts[r.state] = counts.get(r.state, 0) + 1
    running = [r for r in rows if r.state == "running" and r.left_seconds is not None]
    summary = ", ".join(f"{n} {s}" for s, n in sorted(counts.items()))
    if running:
        summary += f"; the longest running one needs ~{_fmt_seconds(max(r.left_seconds for r in running))}"
    return "\n".join(lines) + f"\n\n{summary}\n"
