#!/usr/bin/env python3
"""Run a `dnmm sweep` as Ray tasks and merge their parts into one summary CSV.

Each task runs one shard of the sweep (`dnmm sweep … --shard K/N --jobs 1`) with the dnmm binary
on its worker, on one CPU. A task whose worker dies is run again by Ray (`--retries`), so no row
is lost; a run that fails inside dnmm is a row with its reason, as in `dnmm sweep`. The parts are
joined by `dnmm sweep merge`, which checks that every run is there exactly once; the result
equals, row for row (but `wall_s`), what one `dnmm sweep` on one machine writes.

    python tools/ray/dnmm_ray.py --out all.csv -- \\
        --scenario bounded-orientation --engine physical --draws 200 --seed 1 \\
        --set 'arm.initial_joints_rad[0]=-3.14159..3.14159'

The arguments after `--` are those of `dnmm sweep`, but --out, --shard, --jobs and --plan, which
the driver sets. See docs/scaling.md.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import ray

# Flags of `dnmm sweep` that the driver sets itself.
RESERVED = ("--out", "--shard", "--jobs", "--plan", "--quiet", "-q")
# What --scenario is replaced by on a worker, which receives the file's bytes and writes them
# under the file's own name (dnmm names a scenario by its file name in a row's reason).
SHIPPED = "<scenario shipped by dnmm_ray>"


def default_binary():
    here = os.path.dirname(os.path.abspath(__file__))
    built = os.path.join(here, "..", "..", "target", "release", "dnmm")
    if os.path.isfile(built):
        return os.path.normpath(built)
    return shutil.which("dnmm") or "dnmm"


def parse(argv):
    p = argparse.ArgumentParser(
        prog="dnmm_ray.py",
        description="Run a dnmm sweep as Ray tasks; arguments after -- go to `dnmm sweep`.",
        usage="%(prog)s [options] --out ALL.csv -- SWEEP-ARGS…",
    )
    p.add_argument(
        "--address",
        help="the Ray cluster to join (HOST:6379 or ray://HOST:10001); default: $RAY_ADDRESS, "
        "else a new local cluster",
    )
    p.add_argument(
        "--num-cpus", type=int, help="CPUs of a new local cluster (default: every core)"
    )
    p.add_argument(
        "--dnmm",
        default=default_binary(),
        help="the dnmm binary, at this path on the driver and on every worker "
        "(default: target/release/dnmm of this checkout, else dnmm on PATH)",
    )
    p.add_argument(
        "--tasks",
        type=int,
        help="number of Ray tasks, each one shard of the runs (default: one per run)",
    )
    p.add_argument(
        "--retries",
        type=int,
        default=3,
        help="times Ray runs a task again when its worker died (default 3)",
    )
    p.add_argument(
        "--parts",
        help="keep each task's part in this directory (default: a temporary one, removed "
        "after a good merge)",
    )
    p.add_argument("--out", required=True, help="the merged summary CSV")
    p.add_argument("--quiet", "-q", action="store_true", help="print only errors")
    p.add_argument("sweep", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.sweep[:1] == ["--"]:
        args.sweep = args.sweep[1:]
    for a in args.sweep:
        if a.split("=", 1)[0] in RESERVED:
            p.error(f"{a}: the driver sets this flag of `dnmm sweep` itself")
    for name, value in (("--tasks", args.tasks), ("--num-cpus", args.num_cpus)):
        if value is not None and value < 1:
            p.error(f"{name} {value}: must be at least 1")
    if args.retries < 0:
        p.error(f"--retries {args.retries}: must be 0 or more")
    return args


def scenario_file(sweep):
    """The index and path of a --scenario that names a file on this machine, if any."""
    for i, a in enumerate(sweep):
        if a == "--scenario" and i + 1 < len(sweep):
            path, at = sweep[i + 1], i + 1
        elif a.startswith("--scenario="):
            path, at = a.split("=", 1)[1], i
        else:
            continue
        if os.path.isfile(path):
            return at, path
    return None


class DnmmFailed(Exception):
    """dnmm itself refused a shard (not a failed run, which is a row)."""


class DnmmKilled(Exception):
    """dnmm was killed by a signal (the kernel's OOM killer, say): Ray runs the task again."""


@ray.remote(num_cpus=1)
def run_shard(dnmm, sweep, scenario, index, count):
    with tempfile.TemporaryDirectory(prefix="dnmm-shard-") as tmp:
        args = list(sweep)
        if scenario is not None:
            name, data = scenario
            path = os.path.join(tmp, name)
            with open(path, "wb") as f:
                f.write(data)
            args = [a.replace(SHIPPED, path) for a in args]
        out = os.path.join(tmp, "part.csv")
        cmd = [dnmm, "sweep", *args, "--shard", f"{index}/{count}", "--jobs", "1"]
        # setpriv makes dnmm die with this worker (no orphan runs on); preexec_fn is not safe in
        # Ray's threaded workers.
        setpriv = shutil.which("setpriv")
        wrap = [setpriv, "--pdeathsig", "KILL"] if setpriv else []
        proc = subprocess.run(
            [*wrap, *cmd, "--quiet", "--out", out], capture_output=True, text=True, check=False
        )
        where = f"shard {index}/{count} on {os.uname().nodename}"
        if proc.returncode < 0:
            raise DnmmKilled(f"{where}: dnmm was killed by signal {-proc.returncode}")
        if proc.returncode != 0:
            raise DnmmFailed(
                f"{where}: dnmm exited with {proc.returncode}: {proc.stderr.strip()}"
            )
        with open(out, encoding="utf-8") as f:
            return f.read()


class Progress:
    """A bar on a terminal; elsewhere a line at every tenth of the runs."""

    def __init__(self, total, quiet):
        self.total, self.done, self.quiet = total, 0, quiet
        self.tty = sys.stderr.isatty()
        self.started, self.tenth = time.monotonic(), 0

    def advance(self, runs):
        self.done += runs
        if self.quiet:
            return
        wall = time.monotonic() - self.started
        if self.tty:
            filled = 40 * self.done // self.total
            eta = wall / self.done * (self.total - self.done) if self.done else 0.0
            sys.stderr.write(
                f"\r{'█' * filled}{'░' * (40 - filled)} {self.done}/{self.total} runs, "
                f"{wall:.0f} s wall, eta {eta:.0f} s"
            )
            sys.stderr.flush()
        elif 10 * self.done // self.total > self.tenth:
            self.tenth = 10 * self.done // self.total
            print(f"{self.done}/{self.total} runs, {wall:.1f} s", file=sys.stderr, flush=True)

    def close(self):
        if self.tty and not self.quiet:
            sys.stderr.write("\n")


def connect(args):
    address = args.address or os.environ.get("RAY_ADDRESS")
    quiet = {"logging_level": "WARNING", "log_to_driver": False}
    if address:
        if args.num_cpus is not None:
            sys.exit("error: --num-cpus is for a new local cluster, not for --address")
        ray.init(address=address, **quiet)
    else:
        ray.init(
            address="local", num_cpus=args.num_cpus, include_dashboard=False, **quiet
        )


def refuse(message):
    print(f"error: {message}", file=sys.stderr)
    return 2


def main(argv):
    args = parse(argv)
    try:
        plan = subprocess.run(
            [args.dnmm, "sweep", *args.sweep, "--plan"],
            capture_output=True,
            text=True,
            check=False,
        )
    except OSError as e:
        return refuse(f"--dnmm {args.dnmm}: cannot run it ({e.strerror})")
    if plan.returncode != 0:
        sys.stderr.write(plan.stderr)
        return plan.returncode
    try:
        plan = json.loads(plan.stdout)
        runs = plan["runs"]
    except (ValueError, KeyError):
        sys.stdout.write(plan.stdout)
        return refuse(f"--dnmm {args.dnmm}: `sweep --plan` printed no plan (is it dnmm?)")
    out_dir = os.path.dirname(os.path.abspath(args.out))
    if not os.path.isdir(out_dir) or not os.access(out_dir, os.W_OK):
        return refuse(f"--out {args.out}: its folder {out_dir} is not a writable folder")
    tasks = min(args.tasks or runs, runs)
    sweep, shipped = list(args.sweep), None
    found = scenario_file(sweep)
    if found:
        at, path = found
        with open(path, "rb") as f:
            shipped = (os.path.basename(path), f.read())
        sweep[at] = "--scenario=" + SHIPPED if sweep[at].startswith("--scenario=") else SHIPPED
    try:
        parts = args.parts or tempfile.mkdtemp(prefix="dnmm-ray-parts-")
        os.makedirs(parts, exist_ok=True)
    except OSError as e:
        return refuse(f"--parts {args.parts}: cannot make the folder ({e.strerror})")
    connect(args)
    cpus = int(ray.cluster_resources().get("CPU", 0))
    if not args.quiet:
        print(
            f"ray sweep {plan['sweep']}: {runs} run(s) in {tasks} task(s) on {cpus} CPU(s), "
            f"into {args.out}",
            flush=True,
        )
    started = time.monotonic()
    task = run_shard.options(max_retries=args.retries, retry_exceptions=[DnmmKilled])
    pending = {task.remote(args.dnmm, sweep, shipped, k, tasks): k for k in range(tasks)}
    progress = Progress(runs, args.quiet)
    try:
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1, timeout=1.0)
            for ref in ready:
                k = pending.pop(ref)
                text = ray.get(ref)
                with open(os.path.join(parts, f"part-{k}.csv"), "w", encoding="utf-8") as f:
                    f.write(text)
                progress.advance(len(range(k, runs, tasks)))
    except (ray.exceptions.RayError, KeyboardInterrupt) as e:
        progress.close()
        for ref in pending:
            ray.cancel(ref, force=True)
        cause = getattr(e, "cause", None) or e
        print(f"error: {cause}", file=sys.stderr)
        print(f"the parts received so far are in {parts}", file=sys.stderr)
        return 1
    progress.close()
    wall = time.monotonic() - started
    names = [os.path.join(parts, f"part-{k}.csv") for k in range(tasks)]
    merge = subprocess.run(
        [args.dnmm, "sweep", "merge", *names, "--out", args.out, "--quiet"],
        capture_output=True,
        text=True,
        check=False,
    )
    if merge.returncode != 0:
        sys.stderr.write(merge.stderr)
        print(f"the parts are kept in {parts}", file=sys.stderr)
        return merge.returncode
    if not args.parts:
        shutil.rmtree(parts, ignore_errors=True)
    if not args.quiet:
        print(f"{runs} run(s) in {wall:.2f} s wall on Ray; wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
