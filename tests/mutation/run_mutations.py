#!/usr/bin/env python3
"""Mutation testing of granbend: does the test suite fail when the physics is wrong?

Each mutation in tests/mutation/mutations.txt is a one-line change of a source file (a unique
piece of text and its replacement). The runner keeps a copy of the source tree under
build/mutation/src with its own build directory (configured once, incremental Ninja builds),
applies one mutation at a time to the copy, builds, runs ctest (stopping at the first failure,
with a time limit), puts the file back and records the outcome:

  caught       ctest failed (a test failed, or the suite ran past the time limit)
  survived     every test passed: the suite does not see the change
  not built    the mutated tree did not compile (a bad mutation, not a verdict on the tests)

A mutation whose text is not found exactly once in its file is refused (the run stops before
anything is built), so the list cannot silently go stale when the code changes.

Results accumulate in build/mutation/results.json (a subset run updates only its entries) and
the Markdown report (default docs/mutation.md) is written from them: per mutation, per file, and
the totals. Not part of ctest or CI: run it on demand (docs/mutation.md, "How to run").

  python3 tests/mutation/run_mutations.py                  # all mutations, then the report
  python3 tests/mutation/run_mutations.py --list           # ids and indices
  python3 tests/mutation/run_mutations.py --check          # only validate the list
  python3 tests/mutation/run_mutations.py --file engine/probe.cpp
  python3 tests/mutation/run_mutations.py --only 3,7-9,rve-moment-sign
  python3 tests/mutation/run_mutations.py --status survived  # re-run the survivors
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
DEFAULT_LIST = REPO / "tests" / "mutation" / "mutations.txt"
DEFAULT_WORK = REPO / "build" / "mutation"
DEFAULT_REPORT = REPO / "docs" / "mutation.md"


@dataclass
class Mutation:
    index: int
    id: str
    file: str
    find: str
    replace: str
    why: str
    tags: list[str] = field(default_factory=list)
    equivalent: str = ""  # for a known survivor: why no test can tell it apart


def parse_list(path: Path) -> list[Mutation]:
    """Blocks of `key: value` lines headed by `[id]`; `#` starts a comment line."""
    muts: list[Mutation] = []
    cur: dict[str, str] | None = None
    cur_id = ""

    def finish() -> None:
        if cur is None:
            return
        for key in ("file", "find", "replace", "why"):
            if key not in cur:
                sys.exit(f"{path}: mutation [{cur_id}] has no '{key}:' line")
        muts.append(Mutation(len(muts) + 1, cur_id, cur["file"], cur["find"], cur["replace"], cur["why"],
                             cur.get("tags", "").split(), cur.get("equivalent", "")))

    for lineno, raw in enumerate(path.read_text().splitlines(), 1):
        line = raw.rstrip("\n")
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        m = re.fullmatch(r"\[([A-Za-z0-9_.-]+)\]\s*", line)
        if m:
            finish()
            cur, cur_id = {}, m.group(1)
            if any(x.id == cur_id for x in muts):
                sys.exit(f"{path}:{lineno}: duplicate id [{cur_id}]")
            continue
        m = re.fullmatch(r"(file|find|replace|why|tags|equivalent):(.*)", line)
        if not m or cur is None:
            sys.exit(f"{path}:{lineno}: expected '[id]' or 'key: value', got: {line!r}")
        cur[m.group(1)] = m.group(2).strip()
    finish()
    return muts


def validate(muts: list[Mutation], tree: Path) -> list[str]:
    """Errors: a missing file, or a target text not found exactly once, or a no-op."""
    errors = []
    for m in muts:
        p = tree / m.file
        if not p.is_file():
            errors.append(f"[{m.id}] {m.file}: no such file")
            continue
        n = p.read_text().count(m.find)
        if n != 1:
            errors.append(f"[{m.id}] {m.file}: target text found {n} times (must be exactly once): {m.find!r}")
        if m.find == m.replace:
            errors.append(f"[{m.id}] replacement equals the target text")
    return errors


def select(muts: list[Mutation], only: str | None, files: list[str] | None) -> list[Mutation]:
    chosen = muts
    if files:
        chosen = [m for m in chosen if any(m.file == f or m.file.startswith(f.rstrip("/") + "/") for f in files)]
    if only:
        wanted: set[int] = set()
        for part in only.split(","):
            part = part.strip()
            if re.fullmatch(r"\d+-\d+", part):
                a, b = map(int, part.split("-"))
                wanted.update(range(a, b + 1))
            elif part.isdigit():
                wanted.add(int(part))
            else:
                hit = [m.index for m in muts if m.id == part or part in m.tags]
                if not hit:
                    sys.exit(f"--only: no mutation or tag named {part!r}")
                wanted.update(hit)
        chosen = [m for m in chosen if m.index in wanted]
    return chosen


def tree_files(repo: Path) -> list[str]:
    """Tracked files plus untracked ones that are not ignored (new tests before their commit)."""
    out = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=repo, check=True,
                         capture_output=True).stdout.decode()
    return sorted(f for f in out.split("\0") if f and (repo / f).is_file())


def sync_tree(repo: Path, dst: Path) -> int:
    """Makes dst a copy of the repository's files; copies only what differs, so Ninja rebuilds
    only what changed. Returns the number of files written."""
    files = tree_files(repo)
    wanted = set(files)
    written = 0
    for rel in files:
        s, d = repo / rel, dst / rel
        data = s.read_bytes()
        if d.is_file() and d.read_bytes() == data:
            continue
        d.parent.mkdir(parents=True, exist_ok=True)
        d.write_bytes(data)
        shutil.copymode(s, d)
        written += 1
    for d in sorted(dst.rglob("*"), reverse=True):
        rel = d.relative_to(dst).as_posix()
        if d.is_file() and rel not in wanted:
            d.unlink()
            written += 1
        elif d.is_dir() and not any(d.iterdir()):
            d.rmdir()
    return written


def git_describe(repo: Path) -> str:
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=repo, capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=repo, capture_output=True,
                           text=True).stdout.strip()
    return head + ("+dirty" if dirty else "")


# A test failed (ctest's summary line of a test): ctest --stop-on-failure starts no new test after
# it but waits for the running ones, which a mutation can keep busy for long (a relaxation that
# never converges); the runner stops them itself.
FAILURE = re.compile(r"Test +#\d+: \S+ \.*\s*\*\*\*|\*\*\*(Failed|Timeout|Exception)")


def run_logged(cmd: list[str], log: Path, cwd: Path | None = None, timeout: float | None = None,
               stop_on: re.Pattern | None = None) -> tuple[int, float, bool]:
    """Runs cmd with output to log; kills its whole process group at the timeout, or as soon as
    the log matches stop_on (then the exit code is 8). Returns (exit code, seconds, timed out)."""
    t0 = time.monotonic()
    with open(log, "w") as out:
        proc = subprocess.Popen(cmd, cwd=cwd, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
        try:
            while True:
                try:
                    rc = proc.wait(timeout=1.0)
                    return rc, time.monotonic() - t0, False
                except subprocess.TimeoutExpired:
                    pass
                if timeout is not None and time.monotonic() - t0 > timeout:
                    os.killpg(proc.pid, signal.SIGKILL)
                    proc.wait()
                    return -9, time.monotonic() - t0, True
                if stop_on is not None and stop_on.search(log.read_text(errors="replace")):
                    os.killpg(proc.pid, signal.SIGKILL)
                    proc.wait()
                    return 8, time.monotonic() - t0, False
        except BaseException:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            raise


def failed_tests(log: Path) -> list[str]:
    """The tests whose ctest summary line says they failed; at the time limit, those still running."""
    text = log.read_text(errors="replace")
    names = re.findall(r"Test +#\d+: (\S+) \.*\s*\*\*\*", text)
    if not names:
        started = re.findall(r"Start +\d+: (\S+)", text)
        done = set(re.findall(r"Test +#\d+: (\S+) ", text))
        names = [f"{t} (running)" for t in started if t not in done]
    return names


class Runner:
    def __init__(self, args: argparse.Namespace):
        self.args = args
        self.work: Path = args.work
        self.src = self.work / "src"
        self.build = self.work / "build"
        self.logs = self.work / "logs"
        self.results_path = self.work / "results.json"
        self.results = json.loads(self.results_path.read_text()) if self.results_path.is_file() else {}

    def save(self) -> None:
        self.results_path.write_text(json.dumps(self.results, indent=1, sort_keys=True))

    def prepare(self) -> None:
        for d in (self.src, self.build, self.logs):
            d.mkdir(parents=True, exist_ok=True)
        n = sync_tree(REPO, self.src)
        print(f"copy of the tree: {self.src} ({n} files updated)", flush=True)
        if not (self.build / "build.ninja").is_file():
            print("configuring the copy (once)", flush=True)
            cmd = ["cmake", "-S", str(self.src), "-B", str(self.build), "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
                   "-DGRANBEND_BUILD_BENCH=OFF"]
            rc, _, _ = run_logged(cmd, self.logs / "configure.log")
            if rc != 0:
                sys.exit(f"configure failed: see {self.logs / 'configure.log'}")

    def build_copy(self, log: Path) -> tuple[bool, float]:
        rc, secs, _ = run_logged(["cmake", "--build", str(self.build), "-j", str(self.args.jobs)], log)
        return rc == 0, secs

    def order_fastest_first(self) -> None:
        """ctest starts the tests of highest cost first (its cost data: the slowest, normally).
        Costs inverted from the baseline's times make it start the quickest first, so a mutation
        caught by a quick unit test stops within seconds. Without a baseline log: no cost data,
        registration order."""
        cost = self.build / "Testing" / "Temporary" / "CTestCostData.txt"
        cost.unlink(missing_ok=True)
        log = self.logs / "baseline_ctest.log"
        if not log.is_file():
            return
        times = re.findall(r"Test +#\d+: (\S+) \.+ +Passed +([0-9.]+) sec", log.read_text(errors="replace"))
        if times:
            cost.parent.mkdir(parents=True, exist_ok=True)
            cost.write_text("".join(f"{name} 1 {1000.0 / (float(t) + 0.01):.4f}\n" for name, t in times) + "---\n")

    def ctest(self, log: Path, timeout: float | None) -> tuple[int, float, bool]:
        self.order_fastest_first()
        cmd = ["ctest", "--test-dir", str(self.build), "-j", str(self.args.jobs), "--output-on-failure"]
        if not self.args.no_stop:
            cmd.append("--stop-on-failure")
        cmd += self.args.ctest_arg
        return run_logged(cmd, log, timeout=timeout, stop_on=None if self.args.no_stop else FAILURE)

    def baseline(self) -> float:
        print("baseline: building and testing the unmutated copy", flush=True)
        ok, bsecs = self.build_copy(self.logs / "baseline_build.log")
        if not ok:
            sys.exit(f"the unmutated copy does not build: see {self.logs / 'baseline_build.log'}")
        rc, secs, timed_out = self.ctest(self.logs / "baseline_ctest.log", None)
        if rc != 0:
            sys.exit(f"the unmutated suite fails (rc {rc}): see {self.logs / 'baseline_ctest.log'}; "
                     "mutation results would mean nothing")
        print(f"baseline: build {bsecs:.0f} s, ctest {secs:.0f} s, all tests pass", flush=True)
        self.results["_baseline"] = {"ctest_seconds": round(secs, 1), "when": now(), "commit": git_describe(REPO)}
        self.save()
        return secs

    def run_one(self, m: Mutation, timeout: float) -> dict:
        path = self.src / m.file
        original = path.read_bytes()
        text = original.decode()
        if text.count(m.find) != 1:  # the copy must match the repository (validated there)
            sys.exit(f"[{m.id}] target text not found exactly once in the copy: {path}")
        log_b = self.logs / f"{m.id}.build.log"
        log_t = self.logs / f"{m.id}.ctest.log"
        try:
            path.write_text(text.replace(m.find, m.replace, 1))
            ok, bsecs = self.build_copy(log_b)
            if not ok:
                return {"status": "not built", "build_seconds": round(bsecs, 1), "failed": []}
            rc, tsecs, timed_out = self.ctest(log_t, timeout)
            failed = failed_tests(log_t) if rc != 0 else []
            status = "caught" if rc != 0 else "survived"
            out = {"status": status, "build_seconds": round(bsecs, 1), "ctest_seconds": round(tsecs, 1),
                   "failed": failed[:8], "failed_count": len(failed)}
            if timed_out:
                out["timed_out"] = True
            return out
        finally:
            # The original content, with a fresh mtime: the next build recompiles this file.
            path.write_bytes(original)

    def run(self, muts: list[Mutation]) -> None:
        self.prepare()
        errors = validate(muts, self.src)
        if errors:
            sys.exit("refused:\n  " + "\n  ".join(errors))
        base = self.results.get("_baseline", {}).get("ctest_seconds")
        if not self.args.no_baseline or base is None:
            base = self.baseline()
        timeout = self.args.timeout or max(self.args.timeout_factor * base, base + 120.0)
        print(f"{len(muts)} mutations, ctest time limit {timeout:.0f} s", flush=True)
        # One file after another: the reverted file and the next mutation of it build together.
        for k, m in enumerate(sorted(muts, key=lambda x: (x.file, x.index)), 1):
            print(f"[{k}/{len(muts)}] #{m.index} {m.id} ({m.file}): {m.why}", flush=True)
            r = self.run_one(m, timeout)
            r.update({"when": now(), "commit": git_describe(REPO), "file": m.file, "find": m.find, "replace": m.replace})
            self.results[m.id] = r
            self.save()
            extra = f" by {', '.join(r['failed'][:3])}" if r.get("failed") else ""
            extra += " (time limit)" if r.get("timed_out") else ""
            print(f"    -> {r['status']}{extra}  (build {r.get('build_seconds', 0):.0f} s, ctest "
                  f"{r.get('ctest_seconds', 0):.0f} s)", flush=True)
        # Leave the copy built from the unmutated sources.
        self.build_copy(self.logs / "restore_build.log")


def now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def md_escape(s: str) -> str:
    return s.replace("|", "\\|")


def report(muts: list[Mutation], results: dict, path: Path, command: str) -> str:
    counts = {"caught": 0, "survived": 0, "not built": 0, "not run": 0}
    per_file: dict[str, dict[str, int]] = {}
    rows = []
    for m in muts:
        r = results.get(m.id)
        # A result is stale when the mutation's text changed since it was run.
        if r and (r.get("find") != m.find or r.get("replace") != m.replace or r.get("file") != m.file):
            r = None
        status = r["status"] if r else "not run"
        counts[status] += 1
        f = per_file.setdefault(m.file, {"caught": 0, "survived": 0, "not built": 0, "not run": 0})
        f[status] += 1
        by = ""
        if r and r.get("failed"):
            by = ", ".join(f"`{t}`" for t in r["failed"][:2])
            if r.get("failed_count", 0) > 2:
                by += f" (+{r['failed_count'] - 2})"
        if r and r.get("timed_out"):
            by += " (time limit)"
        issue = " (issue 15)" if "issue15" in m.tags else ""
        run_at = r.get("commit", "") if r else ""
        rows.append(f"| {m.index} | `{m.id}`{issue} | `{m.file}` | {md_escape(m.why)} | **{status}** | {by} | {run_at} |")
    run = counts["caught"] + counts["survived"]
    score = f"{counts['caught']}/{run} = {100.0 * counts['caught'] / run:.1f} %" if run else "n/a"
    lines = ["## Results", "",
             f"Written by `{command}` on {now()} from `build/mutation/results.json`.", "",
             f"**Caught {score}** of the mutations that built ({counts['survived']} survived, "
             f"{counts['not built']} did not build, {counts['not run']} not run).", ""]
    base = results.get("_baseline")
    if base:
        lines += [f"Baseline (unmutated copy, {base['commit']}): ctest passes in {base['ctest_seconds']:.0f} s.", ""]
    lines += ["| file | mutations | caught | survived | not built | not run |", "|---|---|---|---|---|---|"]
    for f, c in sorted(per_file.items()):
        lines.append(f"| `{f}` | {sum(c.values())} | {c['caught']} | {c['survived']} | {c['not built']} | {c['not run']} |")
    lines += ["", "| # | mutation | file | change | outcome | first failing tests | tree |", "|---|---|---|---|---|---|---|"]
    lines += rows
    survivors = [m for m in muts if results.get(m.id, {}).get("status") == "survived"]
    lines += ["", "### Survivors", ""]
    if not survivors:
        lines.append("None.")
    for m in survivors:
        lines.append(f"- `{m.id}` ({m.file}: `{md_escape(m.find)}` -> `{md_escape(m.replace)}`): "
                     + (m.equivalent or "**not explained yet**"))
    body = "\n".join(lines) + "\n"
    # The report's hand-written part (above the marker) is kept; the results below it are replaced.
    marker = "<!-- results below are written by tests/mutation/run_mutations.py -->"
    head = path.read_text().split(marker)[0].rstrip() + "\n\n" if path.is_file() else "# Mutation testing\n\n"
    path.write_text(head + marker + "\n\n" + body)
    return score


def _terminate(signum, frame):  # SIGTERM: unwind, so that the mutated file is put back
    raise KeyboardInterrupt(f"signal {signum}")


def main() -> None:
    signal.signal(signal.SIGTERM, _terminate)
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--list-file", type=Path, default=DEFAULT_LIST, help="the mutation list (default %(default)s)")
    ap.add_argument("--work", type=Path, default=DEFAULT_WORK, help="copy, build and results (default %(default)s)")
    ap.add_argument("--report", type=Path, default=DEFAULT_REPORT, help="Markdown report (default %(default)s)")
    ap.add_argument("--no-report", action="store_true", help="do not write the report")
    ap.add_argument("--list", action="store_true", help="print the mutations and exit")
    ap.add_argument("--check", action="store_true", help="validate the list against the tree and exit")
    ap.add_argument("--only", help="indices, ranges, ids or tags: 1,4-6,rve-moment-sign,issue15")
    ap.add_argument("--file", action="append", help="only mutations of this file (or folder); repeatable")
    ap.add_argument("--status", choices=["survived", "caught", "not built", "not run"],
                    help="only mutations whose last recorded outcome is this")
    ap.add_argument("--jobs", type=int, default=2, help="build and ctest parallelism (default %(default)s)")
    ap.add_argument("--timeout", type=float, help="ctest time limit per mutation [s] (default: from the baseline)")
    ap.add_argument("--timeout-factor", type=float, default=3.0,
                    help="time limit = factor x baseline ctest time, at least baseline + 120 s (default %(default)s)")
    ap.add_argument("--no-baseline", action="store_true", help="reuse the recorded baseline (skip the unmutated run)")
    ap.add_argument("--no-stop", action="store_true", help="run the whole suite for every mutation (slow)")
    ap.add_argument("--ctest-arg", action="append", default=[], help="extra ctest argument, e.g. --ctest-arg=-E --ctest-arg=gui")
    ap.add_argument("--report-only", action="store_true", help="write the report from the recorded results and exit")
    args = ap.parse_args()

    muts = parse_list(args.list_file)
    if args.list:
        for m in select(muts, args.only, args.file):
            print(f"{m.index:3d} {m.id:32s} {m.file:32s} {m.why}")
        return
    errors = validate(muts, REPO)
    if errors:
        sys.exit("refused:\n  " + "\n  ".join(errors))
    if args.check:
        print(f"{len(muts)} mutations, each target found exactly once")
        return
    runner = Runner(args)
    chosen = select(muts, args.only, args.file)
    if args.status:
        chosen = [m for m in chosen if runner.results.get(m.id, {}).get("status", "not run") == args.status]
    command = "python3 tests/mutation/run_mutations.py" + "".join(f" {a}" for a in sys.argv[1:])
    if not args.report_only:
        if not chosen:
            sys.exit("no mutation selected")
        runner.run(chosen)
    summary = {}
    for m in chosen:
        st = runner.results.get(m.id, {}).get("status", "not run")
        summary[st] = summary.get(st, 0) + 1
    print("this run:", ", ".join(f"{v} {k}" for k, v in sorted(summary.items())))
    for m in chosen:
        if runner.results.get(m.id, {}).get("status") == "survived":
            print(f"  survived: #{m.index} {m.id} ({m.file}): {m.why}")
    if not args.no_report:
        score = report(muts, runner.results, args.report, command)
        print(f"report: {args.report} (all mutations: caught {score})")


if __name__ == "__main__":
    main()
