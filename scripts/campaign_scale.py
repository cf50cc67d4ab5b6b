#!/usr/bin/env python3
"""Measure the scale of campaigns and print (or write into the README) the table of the
README's "Campaigns" section.

  cargo build --release && cargo bench --bench campaign   # the criterion rows (optional)
  python3 scripts/campaign_scale.py [--large 10000] [--instructions] [--calibrate] [--cpu-build] [--rounds 3] [--write]

Runs campaigns/paper-robustness.toml (1000 paper-mission runs) on 1 and 2 threads and a
larger campaign of the same file (`--large` runs, 2 threads), each under /usr/bin/time for its
peak memory, and reads the criterion estimates of benches/campaign.rs if they exist. The
1-thread campaign runs --rounds times. With --calibrate, times the Performance table's
reference row (scripts/reference-speed.sh; set REF_TARGET_DIR to reuse its build) before each
round of the 1-thread campaign, after the last one and after the larger campaigns, and gives
each rate at the table's machine speed, which the issue's target (>= 250 runs/s per core) is
judged at: a 1-thread round scaled by the mean of the two timings around it (the machine's speed
drifts over minutes on a shared VM), the median and range of the rounds' scaled rates. With
--cpu-build, also builds hauv for x86-64-v3 CPUs (scripts/cpu-build.sh) and runs the 1-thread
campaign with it in each round too, checking that its runs.csv is the default build's byte for
byte. With --write, replaces the block between `<!-- BEGIN generated: campaign-scale -->` and
`<!-- END generated: campaign-scale -->` in README.md.
"""

import argparse
import json
import os
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
HAUV = pathlib.Path(os.environ.get("HAUV_BIN", ROOT / "target" / "release" / "hauv"))
CAMPAIGN = ROOT / "campaigns" / "paper-robustness.toml"


def run(campaign, threads, out, hauv=HAUV):
    cmd = ["/usr/bin/time", "-f", "%M", str(hauv), "campaign", str(campaign), "--out", str(out),
           "--threads", str(threads), "-q", "--no-report"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed: {p.stderr}")
    rss_kb = int(p.stderr.strip().splitlines()[-1])
    timing = json.loads((out / "timing.json").read_text())
    stats = json.loads((out / "campaign.json").read_text())
    return timing, stats, rss_kb


def reference_factor():
    """How much slower the machine runs now than when the Performance table was measured."""
    p = subprocess.run([str(ROOT / "scripts" / "reference-speed.sh")], capture_output=True, text=True)
    m = re.search(r"factor ([0-9.]+) reference_ms ([0-9.]+)", p.stdout)
    if p.returncode != 0 or not m:
        sys.exit(f"scripts/reference-speed.sh failed: {p.stderr}{p.stdout}")
    return float(m.group(1)), float(m.group(2))


def criterion(name):
    p = ROOT / "target" / "criterion" / "campaign" / name / "new" / "estimates.json"
    if not p.exists():
        return None
    return json.loads(p.read_text())["mean"]["point_estimate"] / 1e6  # ms


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--large", type=int, default=10000)
    ap.add_argument("--write", action="store_true")
    ap.add_argument("--instructions", action="store_true",
                    help="also count the instructions of one run with scripts/campaign-cost.sh (needs valgrind)")
    ap.add_argument("--calibrate", action="store_true",
                    help="also give each rate at the Performance table's machine speed (scripts/reference-speed.sh)")
    ap.add_argument("--cpu-build", action="store_true",
                    help="also run the 1-thread campaign with the x86-64-v3 build (scripts/cpu-build.sh)")
    ap.add_argument("--rounds", type=int, default=3,
                    help="rounds of the 1-thread campaign (each build's, alternating, with --cpu-build); "
                         "with --calibrate each round is timed against the reference row around it")
    a = ap.parse_args()
    if a.rounds < 1:
        ap.error(f"--rounds must be at least 1, got {a.rounds}")
    if a.large < 1:
        ap.error(f"--large must be at least 1, got {a.large}")
    rows = []
    v3 = None
    if a.cpu_build:
        p = subprocess.run([str(ROOT / "scripts" / "cpu-build.sh")], capture_output=True, text=True, cwd=ROOT)
        if p.returncode != 0:
            sys.exit(f"scripts/cpu-build.sh failed: {p.stderr}")
        v3 = ROOT / p.stdout.strip().splitlines()[-1]
    # the reference row's timings (factor, ms), in the order taken
    factors = []
    # per 1-thread build: each round's rate at the table's speed (with --calibrate)
    scaled = {1: [], "v3": []}
    builds = ((1, HAUV),) if v3 is None else ((1, HAUV), ("v3", v3))
    with tempfile.TemporaryDirectory() as t:
        t = pathlib.Path(t)
        results = {}
        # the 1-thread rounds (the two builds alternating in each); each build keeps its fastest
        # round, and every round's records must be the default build's first ones, byte for byte
        round_rates = []
        for k in range(a.rounds):
            if a.calibrate:
                factors.append(reference_factor())
            rates = {}
            for key, binary in builds:
                out = t / f"t1-{key}-{k}"
                r = run(CAMPAIGN, 1, out, binary)
                rates[key] = r[0]["runs_per_second"]
                if key not in results or r[0]["elapsed_s"] < results[key][0]["elapsed_s"]:
                    results[key] = r
                if (out / "runs.csv").read_bytes() != (t / "t1-1-0" / "runs.csv").read_bytes():
                    sys.exit(f"the {key} build's runs.csv of round {k} differs from the default build's")
            round_rates.append(rates)
        if a.calibrate:
            # each round at the mean speed of the timings before and after it
            factors.append(reference_factor())
            for k, rates in enumerate(round_rates):
                f_round = (factors[k][0] + factors[k + 1][0]) / 2
                for key, rate in rates.items():
                    scaled[key].append(rate * f_round)
        results[2] = run(CAMPAIGN, 2, t / "t2")
        large = CAMPAIGN.read_text().replace("runs = 1000", f"runs = {a.large}")
        large_file = ROOT / "campaigns" / f".scale-{os.getpid()}.toml"
        large_file.write_text(large)
        try:
            results["large"] = run(large_file, 2, t / "large")
        finally:
            large_file.unlink()
    if a.calibrate:
        factors.append(reference_factor())
    # the 2-thread campaigns at the mean speed of the timings before and after them; a 1-thread
    # build at the median of its rounds' scaled rates
    f = (factors[-2][0] + factors[-1][0]) / 2 if factors else None
    median = {key: statistics.median(v) for key, v in scaled.items() if v}
    load = os.getloadavg()[0]
    rounds = f"best of {a.rounds}" if a.rounds > 1 else "1 round"
    labels = [(1, f"1000 runs, 1 thread ({rounds})")]
    if v3 is not None:
        labels.append(("v3", f"1000 runs, 1 thread, **x86-64-v3 build** ({rounds})"))
    labels += [(2, "1000 runs, 2 threads"), ("large", f"{a.large} runs, 2 threads")]
    for key, label in labels:
        timing, stats, rss = results[key]
        per_core = timing["runs_per_second"] / timing["threads"]
        row = (f"| `paper-robustness`, {label} | {timing['elapsed_s']:.1f} s | {timing['runs_per_second']:.0f} runs/s "
               f"({per_core:.0f} per thread) | {rss / 1024:.0f} MB |")
        if f is not None and key in median:
            lo, hi = min(scaled[key]), max(scaled[key])
            spread = f" (rounds {lo:.0f}-{hi:.0f})" if a.rounds > 1 else ""
            row += f" **{median[key]:.0f}**{spread} |"
        elif f is not None:
            row += f" **{per_core * f:.0f}** |"
        rows.append(row)
    _, s1000, _ = results[2]
    ci = s1000["all_requirements"]
    top = s1000["sensitivity"][0] if s1000["sensitivity"] else None
    lines = [
        "| campaign | wall | rate | peak memory (RSS) |" + (" runs/s per thread at the table's speed |" if f else ""),
        "|---|---|---|---|" + ("---|" if f else ""),
        *rows,
    ]
    if f is not None:
        per_core = median[1]
        v3_core = median.get("v3")
        # the target is judged on the default build; the x86-64-v3 build is an option for CPUs that have it
        if per_core >= 250:
            verdict = "**met**"
        elif v3_core is not None and v3_core >= 250:
            verdict = "**met with the x86-64-v3 build only**, not with the default build"
        else:
            verdict = "**not met**"
        lines.append("")
        timings = ", ".join(f"{ms:.2f}" for _, ms in factors)
        slow = [x for x, _ in factors]
        lines.append(f"Machine speed (`scripts/reference-speed.sh`, best of 3 each time): the Performance table's reference "
                     f"row (the paper mission, 3.95 ms when the table was measured) ran {timings} ms, timed before each "
                     f"1-thread round, after the last one and after the 2-thread campaigns: this machine's factor, "
                     f"its time now over the table's, was {min(slow):.2f} to {max(slow):.2f}. A 1-thread round's rate times the mean of the two "
                     f"factors around it is its rate at the table's speed, and its row gives the median over the rounds "
                     f"(and their range); the 2-thread rows are scaled by the mean of the last two factors, {f:.2f}. "
                     f"The target, >= 250 runs/s per core, is {verdict} ({per_core:.0f} runs/s on one thread"
                     + (f", {v3_core:.0f} with the x86-64-v3 build" if v3_core is not None else "")
                     + ").")
        drift = (max(slow) - min(slow)) / min(slow)
        if drift > 0.10:
            # the machine's speed moved during the campaigns: the scaled rates carry that uncertainty
            lines.append("")
            lines.append(f"**The machine's speed moved by {100 * drift:.0f}% over these timings**: each scaled rate is "
                         f"uncertain by up to about that much; the instruction counts below do not depend on the load.")
    bench = [(n, criterion(f"paper_robustness_{n}")) for n in ("run", "simulate", "scenario", "draws")]
    if all(v is not None for _, v in bench):
        b = dict(bench)
        lines.append("")
        at_table = f" ({1000 * f / b['run']:.0f} at the table's speed, if the bench ran at this session's machine speed)" if f else ""
        lines.append(f"Criterion (`benches/campaign.rs`): one `paper-robustness` run {b['run']:.1f} ms "
                     f"(the 4000-step simulation with the streaming metrics and connection loads {b['simulate']:.1f} ms, "
                     f"the scenario built from the file with the draws {b['scenario']:.2f} ms, the draws {b['draws'] * 1000:.0f} us): "
                     f"{1000 / b['run']:.0f} runs/s per core{at_table}.")
    if v3 is not None:
        ratio = results["v3"][0]["runs_per_second"] / results[1][0]["runs_per_second"]
        lines.append("")
        lines.append(f"The x86-64-v3 build (`scripts/cpu-build.sh`) ran the 1-thread campaign {ratio:.2f}x as fast as the "
                     f"default build, with the same `runs.csv` byte for byte in every round.")
    if a.instructions:
        def cost(binary):
            env = dict(os.environ, **({"HAUV_BIN": str(binary)} if binary else {}))
            p = subprocess.run([str(ROOT / "scripts" / "campaign-cost.sh"), "1"], capture_output=True, text=True, env=env)
            if p.returncode != 0:
                sys.exit(f"scripts/campaign-cost.sh failed: {p.stderr}")
            m = re.search(r"(\d+) instructions per run, (\d+) per step.*with its set-up (\d+) instructions", p.stdout)
            if not m:
                sys.exit(f"scripts/campaign-cost.sh printed no instruction count: {p.stdout}")
            return m
        m = cost(None)
        lines.append("")
        lines.append(f"Instructions (callgrind, `scripts/campaign-cost.sh`, which the machine's load does not change): "
                     f"the simulation {int(m.group(1)) / 1e6:.1f} M per run, {int(m.group(2)) / 1000:.1f}k per step; "
                     f"a campaign's first run with its set-up (draws, scenario, plant, driver, row) {int(m.group(3)) / 1e6:.1f} M "
                     f"(the later runs of a worker thread remember the mission's motion segments and the parsed parameter file).")
        if v3 is not None:
            m3 = cost(v3)
            lines[-1] += (f" The x86-64-v3 build: {int(m3.group(1)) / 1e6:.1f} M per run, {int(m3.group(2)) / 1000:.1f}k per step "
                          f"({int(m3.group(1)) / int(m.group(1)):.2f} of the default build's).")

        def code(binary):
            p = subprocess.run([str(ROOT / "scripts" / "step-code-size.sh"), "1"], capture_output=True, text=True,
                               env=dict(os.environ, HAUV_BIN=str(binary)))
            if p.returncode != 0:
                sys.exit(f"scripts/step-code-size.sh failed: {p.stderr}")
            head = re.search(r"(\d+) I1 misses per step .*hot code ([\d.]+) KB", p.stdout)
            mix = re.search(r"mix per step: (.*)", p.stdout)
            if not head or not mix:
                sys.exit(f"scripts/step-code-size.sh printed no code size or mix: {p.stdout}")
            return f"hot code {head.group(2)} KB, {head.group(1)} I1 misses per step; the mix: {mix.group(1)}"
        lines.append("")
        lines.append("Code per step (`scripts/step-code-size.sh`: callgrind's cache model of this CPU, every instruction "
                     f"a step executes by class): {code(ROOT / 'target' / 'release' / 'hauv')}.")
        if v3 is not None:
            lines[-1] += f" The x86-64-v3 build: {code(v3)}."
    lines.append("")
    verdict = (f"The 1000 runs: {s1000['passed']}/{s1000['runs']} meet every requirement, P = {ci['estimate']:.4f}, "
               f"95% interval [{ci['lower']:.4f}, {ci['upper']:.4f}]")
    if s1000.get("demonstrated_reliability_95") is not None:
        verdict += f"; no failure: reliability >= {s1000['demonstrated_reliability_95']:.4f} demonstrated at 95% confidence"
    if top is not None:
        verdict += f"; the strongest driver `{top['key']}` (rho {top['strongest_rho']:+.2f} with `{top['strongest_metric']}`)"
    lines.append(verdict + f". Measured with a load average of {load:.1f} on 2 cores shared with other jobs.")
    block = "\n".join(lines) + "\n"
    print(block, end="")
    if a.write:
        readme = ROOT / "README.md"
        text = readme.read_text()
        pat = re.compile(r"(<!-- BEGIN generated: campaign-scale -->\n).*?(<!-- END generated: campaign-scale -->)", re.S)
        if not pat.search(text):
            sys.exit("README.md has no campaign-scale block")
        readme.write_text(pat.sub(lambda m: m.group(1) + block + m.group(2), text))


if __name__ == "__main__":
    main()
