#!/usr/bin/env bash
# The code a paper-robustness campaign run's step executes, and what it costs the instruction
# cache: callgrind (only sim::engine::simulate, 2 runs) with its cache model (the I1 cache it
# reads from this CPU, e.g. 32 KB, 8-way, 64-byte lines) and per-instruction counts. Prints the
# instructions and I1 misses per step, the hot code (every instruction executed at least once
# per step on average, in 64-byte lines), the instruction mix per step of hauv's own code
# (packed and scalar f64 arithmetic, SSE/AVX loads and stores, register moves and shuffles,
# other SSE/AVX work, compares and branches, other integer work) and the functions that hold
# most of the hot code.
# The step is bound by its code size as much as by its arithmetic (README, "Scale"): a change
# that cuts instructions but grows the hot code can run slower, so compare both, then time the
# two builds interleaved. Counts do not depend on the machine's load.
# Usage: scripts/step-code-size.sh [TOP]   (TOP functions listed, default 12; needs valgrind,
# objdump, nm and python3; HAUV_BIN=path measures that binary instead of building target/release/hauv)
set -euo pipefail
cd "$(dirname "$0")/.."
top=${1:-12}
[[ "$top" =~ ^[0-9]+$ ]] || { echo "step-code-size: TOP must be a whole number, not '$top'" >&2; exit 2; }
for tool in valgrind objdump nm python3; do
  command -v "$tool" > /dev/null || { echo "step-code-size: $tool is not installed" >&2; exit 2; }
done
hauv=${HAUV_BIN:-target/release/hauv}
[[ -n "${HAUV_BIN:-}" ]] || cargo build --release --quiet --bin hauv
[[ -x "$hauv" ]] || { echo "step-code-size: no executable $hauv" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
runs=2
sed -e "s#^scenario = \"\.\./#scenario = \"$PWD/#" -e "s/^runs = .*/runs = $runs/" campaigns/paper-robustness.toml > "$tmp/c.toml"
valgrind --tool=callgrind --cache-sim=yes --dump-instr=yes --callgrind-out-file="$tmp/cg" \
  --toggle-collect='hauv::sim::engine::simulate*' \
  "$hauv" campaign "$tmp/c.toml" --out "$tmp/out" --threads 1 -q --no-report 2> "$tmp/log" > /dev/null \
  || { echo "step-code-size: the campaign under callgrind failed:" >&2; tail -n 5 "$tmp/log" >&2; exit 1; }
dt=$(sed -n '/^\[simulation\]/,/^\[/s/^dt *= *\([0-9.eE+-]*\).*/\1/p' scenarios/paper-trajectory.toml | head -n 1)
objdump -d --no-show-raw-insn "$hauv" > "$tmp/asm"
nm -C -S --defined-only "$hauv" > "$tmp/syms"
python3 - "$tmp/cg" "$tmp/out/manifest.json" "$dt" "$runs" "$tmp/asm" "$tmp/syms" "$top" "$hauv" <<'PY'
import bisect, collections, json, os, re, sys

cg, manifest, dt, runs, asm, syms, top, binary = sys.argv[1:]
binary = os.path.realpath(binary)
steps = round(json.load(open(manifest))["duration"] / float(dt)) * int(runs)
events, totals, i1 = None, None, "?"
counts = collections.Counter()  # hauv's own instructions (callgrind gives a library's relative to it)
addr, after_call, own, objects = 0, False, False, {}
for line in open(cg):
    if line.startswith(("ob=", "cob=")):
        # an object's name comes with its first mention, in either; `ob=` sets the object of
        # the cost lines that follow
        m = re.match(r"c?ob=\((\d+)\)\s*(.*)", line.strip())
        if m and m.group(2):
            objects[m.group(1)] = os.path.realpath(m.group(2))
        if line.startswith("ob="):
            own = bool(m) and objects.get(m.group(1)) == binary
    elif line.startswith("desc: I1 cache:"):
        i1 = line.split(":", 2)[2].strip()
    elif line.startswith("events:"):
        events = line.split()[1:]
    elif line.startswith(("summary:", "totals:")):
        totals = [int(v) for v in line.split()[1:]]
    elif line.startswith("calls="):
        after_call = True  # the next cost line is the call's inclusive cost
    elif line[:1] in "0123456789+-*":
        parts = line.split()
        a = parts[0]
        if a.startswith("0x"):
            addr = int(a, 16)
        elif a[0] in "+-":
            addr += int(a)
        elif a != "*":
            continue
        if after_call:
            after_call = False
        elif len(parts) > 2 and own:
            counts[addr] += int(parts[2])  # positions "instr line", then Ir first
if not events or not totals:
    sys.exit("step-code-size: callgrind wrote no totals")
total = dict(zip(events, totals))
known, ops = set(), {}
for l in open(asm):
    m = re.match(r"\s*([0-9a-f]+):\s+(\S+)\s*(.*)", l)
    if m:
        a = int(m.group(1), 16)
        known.add(a)
        ops[a] = (m.group(2), m.group(3))


PREFIXES = ("lock", "rep", "repz", "repnz", "repe", "repne", "notrack", "bnd", "data16", "cs", "ds")


def kind(op, args):
    """The class of an x86 instruction as objdump prints it (AT&T syntax; a VEX form `v...` as
    its SSE form, FMA as arithmetic)."""
    while op in PREFIXES and args:
        op, _, args = args.partition(" ")
    memory, simd = "(" in args, re.search(r"%[xyz]mm", args) is not None
    base = op[1:] if op.startswith("v") and op != "vzeroupper" else op
    if re.fullmatch(r"(add|sub|mul|div|sqrt|min|max)p[sd]|f?n?m(add|sub)\d+p[sd]", base):
        return "packed f64 arithmetic"
    if re.fullmatch(r"(add|sub|mul|div|sqrt|min|max)s[sd]|f?n?m(add|sub)\d+s[sd]", base):
        return "scalar f64 arithmetic"
    if simd and re.fullmatch(r"(and|andn|or|xor)p[sd]|cmp\w*[ps][sd]|u?comis[sd]|cvt\w+|round[ps][sd]", base):
        return "other SSE/AVX (logic, compares, conversions)"
    if simd and re.fullmatch(r"mov(apd|upd|aps|ups|sd|ss|q|d|hpd|lpd|hps|lps|ddup|hlps|lhps)|unpck[lh]p[sd]|shufp[sd]|pshufd|blendv?p[sd]|broadcasts[sd]|permilpd|insertf128|extractf128", base):
        return "SSE/AVX loads and stores" if memory else "SSE/AVX register moves and shuffles"
    if base.startswith(("j", "cmov", "set", "cmp", "test")) or base in ("call", "ret"):
        return "branches and integer compares"
    return "other integer"
hot = [a for a, c in counts.items() if c >= steps and a in known]
if not hot:
    sys.exit("step-code-size: no instruction ran once per step (is this the binary that ran?)")
table = []
for l in open(syms):
    p = l.split(" ", 3)
    if len(p) == 4 and p[2] in "tTwW":
        table.append((int(p[0], 16), int(p[1], 16), p[3].strip()))
table.sort()
starts = [s[0] for s in table]
lines, by_fn = set(), collections.defaultdict(set)
for a in hot:
    lines.add(a // 64)
    i = bisect.bisect_right(starts, a) - 1
    name = table[i][2] if i >= 0 and a < table[i][0] + table[i][1] else "(unnamed)"
    by_fn[name].add(a // 64)
print(f"paper-robustness: {steps} steps ({runs} runs): {total['Ir'] / steps:.0f} instructions per step, "
      f"{total.get('I1mr', 0) / steps:.0f} I1 misses per step (I1 {i1}); hot code "
      f"{len(lines) * 64 / 1024:.1f} KB ({len(hot)} instructions executed at least once per step)")
mix = collections.Counter()
for a, c in counts.items():
    if a in ops:
        mix[kind(*ops[a])] += c
executed = sum(mix.values())
print("  mix per step: " + ", ".join(f"{k} {v / steps / 1000:.2f}k ({100 * v / executed:.1f}%)" for k, v in mix.most_common())
      + f" (hauv's own code, {100 * executed / total['Ir']:.1f}% of the step's instructions; the rest is the C library's)")
for name, ls in sorted(by_fn.items(), key=lambda kv: -len(kv[1]))[: int(top)]:
    print(f"  {len(ls) * 64 / 1024:5.1f} KB  {name[:120]}")
PY
