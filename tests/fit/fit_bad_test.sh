# Part of tests/fit_test.sh, sourced by it (its variables, ok, bad and expect2): bad
# input exits 2 with a one-line message: LCM logs made from a good one, CSV logs, options.

echo "fit: bad LCM logs exit 2 with a one-line message"
LL="$R/lockstep/run.lcmlog"
# logs made from the good one with the lcm package and the generated types: one cut in the middle
# of an event, one without the state channel, one with a state missing, one with a failed plant
# status in the middle, one with a broken event marker
PYTHONPATH="$BUILD/lcmgen/python${PYTHONPATH:+:$PYTHONPATH}" python3 - "$LL" "$tmp" <<'PY' >"$tmp/mkbad.txt" 2>&1 || bad "making the bad LCM logs: $(cat "$tmp/mkbad.txt")"
import struct, sys
import lcm
from wmr import state_t
src, d = sys.argv[1], sys.argv[2]
raw = open(src, "rb").read()
# event boundaries: magic (4), event number (8), timestamp (8), channel and data lengths (4 + 4)
starts, pos = [], 0
while pos < len(raw):
    magic, _, _, cl, dl = struct.unpack(">IqqII", raw[pos:pos + 28])
    assert magic == 0xEDA1DA01
    starts.append(pos)
    pos += 28 + cl + dl
k = len(starts) // 2
mid = starts[k]
open(d + "/trunc.lcmlog", "wb").write(raw[:mid + (starts[k + 1] - mid) // 2])  # event k cut in half
open(d + "/marker.lcmlog", "wb").write(raw[:mid] + b"\0" + raw[mid + 1:])  # its marker broken
print("cut", k, mid)
events = list(lcm.EventLog(src, "r"))
def write(name, evs):
    log = lcm.EventLog(d + "/" + name, "w", overwrite=True)
    for e in evs:
        log.write_event(e.timestamp, e.channel, e.data)
    log.close()
write("nostate.lcmlog", [e for e in events if e.channel != "WMR_STATE"])
states = [i for i, e in enumerate(events) if e.channel == "WMR_STATE"]
gap = [e for i, e in enumerate(events) if i != states[len(states) // 2]]
write("gap.lcmlog", gap)
fail = []
for i, e in enumerate(events):
    if i == states[len(states) // 2]:
        m = state_t.decode(e.data)
        m.status, m.status_name = 5, "off_terrain"
        e = type("E", (), {"timestamp": e.timestamp, "channel": e.channel, "data": m.encode()})
    fail.append(e)
write("failed.lcmlog", fail)
# non-finite values (the CSV reader rejects them; the LCM reader once replayed them): a NaN torque
# in the middle, a NaN delta_1 in the first state, an infinite rate at step 100
def patched(name, which, edit):
    out = []
    for i, e in enumerate(events):
        if e.channel == "WMR_STATE":
            m = state_t.decode(e.data)
            if which(m):
                edit(m)
                e = type("E", (), {"timestamp": e.timestamp, "channel": e.channel, "data": m.encode()})
        out.append(e)
    write(name, out)
mid = state_t.decode(events[states[len(states) // 2]].data).step
def put(m, field, i, v):
    a = list(getattr(m, field))
    a[i] = v
    setattr(m, field, a)
def set_tau(m): put(m, "tau", 0, float("nan"))
def set_delta(m): put(m, "q", 18, float("nan"))
def set_qd(m): put(m, "qd", 5, float("inf"))
patched("nantau.lcmlog", lambda m: m.step == mid, set_tau)
patched("nandelta.lcmlog", lambda m: m.step == 0, set_delta)
patched("infqd.lcmlog", lambda m: m.step == 100, set_qd)
print("mid", mid)
PY
read -r _ cutev cutpos <"$tmp/mkbad.txt"
midstep=$(sed -n 's/^mid //p' "$tmp/mkbad.txt")
echo "    bad logs made from the good one (the truncated one ends inside event $cutev, which starts at byte $cutpos)"
: >"$tmp/empty.lcmlog"
expect2 "LCM: missing log" "cannot open '$tmp/none.lcmlog'" "$RIGSC" --lcm-log "$tmp/none.lcmlog"
expect2 "LCM: empty log" "empty.lcmlog: empty file (no LCM events)" "$RIGSC" --lcm-log "$tmp/empty.lcmlog"
expect2 "LCM: log cut in the middle of an event" "trunc.lcmlog: truncated LCM log: event $cutev at byte $cutpos is cut short" "$RIGSC" --lcm-log "$tmp/trunc.lcmlog"
expect2 "LCM: broken event marker" "marker.lcmlog: corrupt LCM log: no event marker at byte $cutpos" "$RIGSC" --lcm-log "$tmp/marker.lcmlog"
expect2 "LCM: no state channel" "nostate.lcmlog: no state messages on channel 'WMR_STATE'" "$RIGSC" --lcm-log "$tmp/nostate.lcmlog"
expect2 "LCM: wrong --prefix" "no state messages on channel 'FOO_STATE'" "$RIGSC" --lcm-log "$LL" --prefix FOO_
expect2 "LCM: a missing state (gap)" "states missing" "$RIGSC" --lcm-log "$tmp/gap.lcmlog"
expect2 "LCM: plant failed in the middle" "has plant status 5 'off_terrain'" "$RIGSC" --lcm-log "$tmp/failed.lcmlog"
expect2 "LCM: NaN torque in the middle" "the state of step $midstep: field tau[0] (tau_1) is not finite (nan)" "$RIGSC" --lcm-log "$tmp/nantau.lcmlog"
expect2 "LCM: NaN delta_1 in the first state" "the state of step 0: field q[18] (delta_1) is not finite (nan)" "$RIGSC" --lcm-log "$tmp/nandelta.lcmlog"
expect2 "LCM: infinite rate at step 100" "the state of step 100: field qd[5] (u_2_dot) is not finite (inf)" "$RIGSC" --lcm-log "$tmp/infqd.lcmlog"
expect2 "LCM: decimated states (real time, --state-rate 100)" "record in lockstep" "$RIGSC" --lcm-log "$R/realtime/run.lcmlog"
expect2 "LCM: rig at another rate than the scenario's dt" "the scenario's solver.dt is 0.002 s" "$RIGSC" --lcm-log "$LL" --set solver.dt=0.002
expect2 "LCM: a CSV given as --lcm-log" "not an LCM log (no event marker at byte 0)" "$RIGSC" --lcm-log "$R/lockstep/trajectory.csv"
expect2 "LCM: an LCM log given as the CSV" "an LCM log, not a trajectory CSV: give it as --lcm-log" "$RIGSC" "$LL"

echo "fit: bad input exits 2 with a one-line message"
L="$tmp/log/trajectory.csv"
: >"$tmp/empty.csv"
head -1 "$L" >"$tmp/hdr.csv"
head -c $(($(stat -c %s "$L") - 7)) "$L" >"$tmp/trunc.csv"
head -20 "$L" >"$tmp/short.csv"; head -21 "$L" | tail -1 | cut -d, -f1-30 >>"$tmp/short.csv"
head -10 "$L" >"$tmp/nan.csv"; head -11 "$L" | tail -1 | sed 's/^\([^,]*\),[^,]*,/\1,nan,/' >>"$tmp/nan.csv"
python3 - "$L" "$tmp/notau.csv" <<'PY'
import sys
rows = [l.rstrip("\n").split(",") for l in open(sys.argv[1])]
k = rows[0].index("tau_2")
open(sys.argv[2], "w").write("".join(",".join(r[:k] + r[k + 1:]) + "\n" for r in rows))
PY
sed -e '1s/$/,t/' -e '2,$s/$/,99/' "$L" >"$tmp/dupt.csv"
expect2 "duplicate column" "dupt.csv:1: duplicate column 't' (columns 1 and $(($(head -1 "$L" | tr ',' '\n' | wc -l) + 1)))" "$SC" "$tmp/dupt.csv"
head -5 "$L" >"$tmp/nul.csv"; head -6 "$L" | tail -1 | sed 's/,/,9\x00/5' >>"$tmp/nul.csv"; tail -n +7 "$L" >>"$tmp/nul.csv"
expect2 "NUL byte in a row" "nul.csv:6: NUL byte in line" "$SC" "$tmp/nul.csv"
expect2 "missing CSV" "cannot open '$tmp/none.csv'" "$SC" "$tmp/none.csv"
expect2 "empty CSV" "empty.csv: empty file" "$SC" "$tmp/empty.csv"
expect2 "header only" "hdr.csv: no data rows" "$SC" "$tmp/hdr.csv"
expect2 "truncated CSV (no end of line)" "trunc.csv:$(wc -l <"$L"): truncated row" "$SC" "$tmp/trunc.csv"
expect2 "short row" "short.csv:21: 30 fields" "$SC" "$tmp/short.csv"
expect2 "non-finite value" "nan.csv:11: column 'u_1': not a finite number" "$SC" "$tmp/nan.csv"
expect2 "missing tau column" "notau.csv:1: no column 'tau_2'" "$SC" "$tmp/notau.csv"
expect2 "unknown channel" "--channel 'zeta': 'zeta' is not a coordinate" "$SC" "$L" --channel zeta
expect2 "unknown parameter" "unknown parameter 'k_9'" "$SC" "$L" --param k_9=1:2
expect2 "lower > upper" "lower bound 5 > upper bound 2" "$SC" "$L" --param k_1=5:2
expect2 "initial outside bounds" "initial value 50 outside [1, 20]" "$SC" "$L" --param k_1=1:20:50
expect2 "non-finite bound" "must be finite numbers" "$SC" "$L" --param k_1=1:inf
expect2 "bad scenario key" "unknown key 'solver.dtt'" "$SC" "$L" --set solver.dtt=1
expect2 "rows not whole steps of dt" "is not a whole number of steps" "$SC" "$L" --set solver.dt=0.003
expect2 "negative --window0" "--window0 '-1': expected a finite number >= 0" "$SC" "$L" --window0 -1
expect2 "unknown --precondition" "--precondition 'lm': expected gn, whiten or none" "$SC" "$L" --precondition lm
expect2 "--prefix without --lcm-log" "--prefix applies to --lcm-log only" "$SC" "$L" --prefix WMR_
