#!/bin/sh
# sweep behaviours through the molesim executable (issue 3). usage: sweep_test.sh MOLESIM DIR CASE
# Each case prints what it compared and exits non-zero on the first difference.
set -u
M=$1
D=$2
CASE=$3
rm -rf "$D" && mkdir -p "$D" && cd "$D" || exit 1

fail() {
    echo "FAIL: $*" >&2
    exit 1
}
same() { # same FILE_A FILE_B WHAT
    cmp -s "$1" "$2" || { cmp "$1" "$2" >&2; fail "$3: $1 and $2 differ"; }
    echo "ok: $3 ($(wc -l <"$1") lines identical)"
}
run() { # run ARGS...: molesim must succeed
    "$M" "$@" >/dev/null || fail "molesim $* exited $?"
}

# a grid big enough to interrupt on rk45 (about 1 s on 2 cores); a sanitizer build is 15-50x
# slower, so there a 600-group grid takes as long and keeps the interrupting cases in time
SMALL="--grid paper --engine rk45"
if ldd "$M" 2>/dev/null | grep -q 'libasan'; then
    SMALL="--vary M0=0.1:1.1:0.2 --vary k0=0.5:9.5:1 --vary k1=0.5:9.5:1 --engine rk45"
fi

case $CASE in
jobs)
    # byte-identical output for any worker count
    run sweep --grid paper --jobs 1 --out j1.csv
    for j in 2 4; do
        run sweep --grid paper --jobs $j --out j$j.csv
        same j1.csv j$j.csv "--jobs 1 vs --jobs $j, paper grid"
    done
    # a grid smaller than the workers, and one that is not a multiple of any chunk size
    run sweep --vary N=0:600:7 --jobs 1 --out n1.csv
    run sweep --vary N=0:600:7 --jobs 4 --out n4.csv
    same n1.csv n4.csv "--jobs 1 vs 4, 86 groups"
    run sweep --vary k1=1:2:1 --jobs 4 --out t4.csv
    run sweep --vary k1=1:2:1 --jobs 1 --out t1.csv
    same t1.csv t4.csv "--jobs 1 vs 4, 2 groups"
    # stdout streaming is the same bytes as the file
    "$M" sweep --grid paper --jobs 2 >stdout.csv || fail "sweep to stdout"
    same j1.csv stdout.csv "--out vs stdout"
    # more workers than cores: chunks arrive out of grid order from 15 children and are
    # written in order; the summary (counts, max and min, folded in grid order) is the same
    for j in 1 16; do
        "$M" sweep --grid paper --jobs $j --json --out s$j.csv >s$j.json || fail "--jobs $j --json"
        sed 's/"wall_s": [^,]*, //; s/"jobs": [0-9]*, //; s/"csv": "[^"]*"//' s$j.json >s$j.txt
    done
    same j1.csv s16.csv "--jobs 1 vs --jobs 16, paper grid"
    same s1.txt s16.txt "--json summary, --jobs 1 vs 16"
    ;;
resume)
    # deterministic: a .part cut at arbitrary bytes (mid-row, mid-header) resumes to the same
    # file (analytic, 3000 groups (400 kB): six resumes cost 1 s under ASan, a loaded machine
    # included, where six of the paper grid took most of the test's time)
    CUTGRID="--vary M0=0.1:1.1:0.2 --vary k0=0.5:9.5:1 --vary k1=0.5:9.5:1 --vary N=0:40:10"
    run sweep $CUTGRID --jobs 2 --out afull.csv
    size=$(wc -c <afull.csv)
    for cut in 150 300 4567 100000 $((size / 2 + 17)) $((size - 3)); do
        head -c $cut afull.csv >cut.csv.part
        run sweep $CUTGRID --jobs 2 --out cut.csv
        [ -e cut.csv.part ] && fail "cut.csv.part left behind"
        same afull.csv cut.csv "resume from a .part cut at byte $cut"
        rm -f cut.csv
    done
    run sweep $SMALL --jobs 2 --out full.csv
    # real: kill -9 midway (twice), rerun, compare; retry sooner if a run finished first
    killed=0
    for delay in 0.5 0.3 0.2 0.1 0.05; do
        rm -f k.csv k.csv.part
        "$M" sweep $SMALL --jobs 2 --out k.csv >/dev/null 2>&1 &
        pid=$!
        sleep $delay
        kill -9 $pid 2>/dev/null
        wait $pid 2>/dev/null
        [ -e k.csv ] && continue
        rows=$(($(wc -l <k.csv.part) - 2))
        # a second interruption of the resumed run
        "$M" sweep $SMALL --jobs 2 --out k.csv >/dev/null 2>&1 &
        pid=$!
        sleep 0.1
        kill -9 $pid 2>/dev/null
        wait $pid 2>/dev/null
        run sweep $SMALL --jobs 2 --out k.csv
        [ -e k.csv.part ] && fail "k.csv.part left behind"
        same full.csv k.csv "kill -9 after ${delay} s ($rows rows written), again, then resume"
        killed=1
        break
    done
    [ $killed = 1 ] || fail "could not interrupt a run (every run finished first)"
    # workers killed: the parent reports it and a rerun completes
    rm -f w.csv w.csv.part
    "$M" sweep $SMALL --jobs 2 --out w.csv >/dev/null 2>err.txt &
    pid=$!
    sleep 0.2
    pkill -9 -P $pid 2>/dev/null || true
    wait $pid
    rc=$?
    if [ ! -e w.csv ]; then
        [ $rc = 1 ] || fail "a killed worker must make the sweep exit 1 (got $rc)"
        grep -q "rerun the same command" err.txt || fail "no rerun hint: $(cat err.txt)"
    fi
    run sweep $SMALL --jobs 2 --out w.csv
    same full.csv w.csv "a worker killed, then resume"
    # a complete file of the same command is not recomputed; another command is refused
    "$M" sweep $SMALL --out full.csv --json | grep -q '"already_done": true' ||
        fail "a complete file was recomputed"
    cp full.csv before.csv
    "$M" sweep --grid paper --set N=10 --out full.csv 2>err.txt
    rc=$?
    [ $rc = 2 ] || fail "another command on the same file: exit $rc, want 2"
    grep -q "holds a different sweep" err.txt || fail "refusal message: $(cat err.txt)"
    same before.csv full.csv "another command refused, file untouched"
    head -c 5000 full.csv >other.csv.part
    "$M" sweep --grid paper --out other.csv 2>err.txt
    [ $? = 2 ] || fail "another command on a .part must be refused"
    echo "ok: different commands refused on a finished file and on a .part"
    ;;
mpi)
    # rank 0 writes the bytes of a serial run (mpirun needs --allow-run-as-root as root)
    MPIRUN=$4
    ROOT=""
    [ "$(id -u)" = 0 ] && ROOT=--allow-run-as-root
    run sweep --grid paper --jobs 1 --out serial.csv
    "$MPIRUN" --oversubscribe $ROOT -n 2 "$M" sweep --grid paper --out mpi.csv >out.txt 2>&1 ||
        fail "mpirun: $(cat out.txt)"
    same serial.csv mpi.csv "mpirun -n 2 vs serial, paper grid"
    run sweep --vary N=0:600:5 --jobs 1 --out s2.csv
    "$MPIRUN" --oversubscribe $ROOT -n 2 "$M" sweep --vary N=0:600:5 --out m2.csv >out.txt 2>&1 ||
        fail "mpirun: $(cat out.txt)"
    same s2.csv m2.csv "mpirun -n 2 vs serial, Figure 10 grid"
    ;;
shards)
    run sweep --grid paper --jobs 1 --out serial.csv
    for i in 1 2 3; do run sweep --grid paper --shard $i/3 --out s$i.csv; done
    run merge s3.csv s1.csv s2.csv --out merged.csv
    same serial.csv merged.csv "3 shards merged (given out of order) vs one run"
    run sweep --grid paper --shard 1/1 --out one.csv
    run merge one.csv --out merged1.csv
    same serial.csv merged1.csv "shard 1/1 merged vs one run"
    run sweep --grid paper --set N=5 --shard 2/3 --out other2.csv
    run sweep --grid paper --shard 2/4 --out q2.csv
    head -c 50000 s3.csv >cut3.csv
    for bad in "s1.csv s2.csv" "s1.csv s1.csv s2.csv s3.csv" "s1.csv other2.csv s3.csv" \
        "s1.csv q2.csv s3.csv" "serial.csv" "s1.csv s2.csv cut3.csv"; do
        # shellcheck disable=SC2086
        "$M" merge $bad --out bad.csv 2>err.txt
        rc=$?
        [ $rc = 2 ] || fail "merge $bad: exit $rc, want 2"
        [ "$(wc -l <err.txt)" = 1 ] || fail "merge $bad: not one line: $(cat err.txt)"
        [ -e bad.csv ] && fail "merge $bad left bad.csv"
        echo "ok: merge $bad refused: $(cat err.txt)"
    done
    ;;
schema)
    run sweep --grid paper --out g.csv
    head -1 g.csv | grep -q '^# molesim [0-9.]* sweep scene=paper engine=analytic grid=M0=0.1:1.1:0.2,M1=0.1:1.1:0.2,M2=0.1:1.1:0.2,k0=0.5:9.5:1,k1=0.5:9.5:1 groups=21600 id=[0-9a-f]\{16\}$' ||
        fail "header: $(head -1 g.csv)"
    want="group,M0_kg,M1_kg,M2_kg,k0_N_mm,k1_N_mm,preload_mm,gap_mm,mu,mu_s,N_N,g_m_s2,e,t_max_s,finished,end,S_mm,max_backward_mm,first_impact_s,housing_vmax_m_s,impacts,crc32c"
    [ "$(sed -n 2p g.csv)" = "$want" ] || fail "columns: $(sed -n 2p g.csv)"
    [ "$(wc -l <g.csv)" = 21602 ] || fail "rows: $(wc -l <g.csv), want 21600 + 2"
    awk -F, 'NR > 2 && (NF != 22 || $1 != NR - 3) { print "row " NR ": " $0; exit 1 }' g.csv ||
        fail "a row with the wrong field count or out of order"
    # every row's check is the documented one, computed by another CRC-32C (a table in
    # Python): of "ID," then the row up to the comma before the check
    if command -v python3 >/dev/null; then
        python3 - g.csv <<'PY' || fail "a row's crc32c is not the CRC-32C of id and row"
import re, sys
T = []
for i in range(256):
    c = i
    for _ in range(8):
        c = 0x82F63B78 ^ (c >> 1) if c & 1 else c >> 1
    T.append(c)
def crc32c(data):
    c = 0xFFFFFFFF
    for b in data:
        c = T[(c ^ b) & 0xFF] ^ (c >> 8)
    return c ^ 0xFFFFFFFF
lines = open(sys.argv[1], "rb").read().split(b"\n")
seed = re.search(rb" id=([0-9a-f]{16})", lines[0]).group(1) + b","
rows = [r for r in lines[2:] if r][::37]  # every 37th row: 584 of the 21600, in 0.1 s
bad = [r for r in rows if b"%08x" % crc32c(seed + r[:-8]) != r[-8:]]
print("ok: %d of %d rows checked carry the CRC-32C of id and row" % (len(rows) - len(bad), len(rows)))
sys.exit(1 if bad or len(rows) != 584 else 0)
PY
    else
        echo "skipped: the crc32c column against Python (no python3)"
    fi
    # grid order: k1 fastest, M0 slowest; values as --set would give them (0.7, not 0.70..01)
    [ "$(sed -n 3p g.csv | cut -d, -f1-6)" = "0,0.1,0.1,0.1,0.5,0.5" ] || fail "row 0"
    [ "$(sed -n 4p g.csv | cut -d, -f1-6)" = "1,0.1,0.1,0.1,0.5,1.5" ] || fail "row 1"
    [ "$(sed -n 21602p g.csv | cut -d, -f1-6)" = "21599,1.1,1.1,1.1,9.5,9.5" ] || fail "last row"
    grep -q '^[0-9]*,0\.7,' g.csv || fail "no M0 = 0.7 printed as 0.7"
    grep -q '70000000' g.csv && fail "a value printed with rounding noise"
    # the summary object
    "$M" sweep --grid paper --json >s.json || fail "--json"
    [ "$(wc -l <s.json)" = 1 ] || fail "--json is not one line"
    for k in '"groups": 21600' '"finished": ' '"max": {"group": ' '"min": {"group": ' \
        '"S_mm": ' '"params": {"M0": ' '"wall_s": ' '"csv": null'; do
        grep -q "$k" s.json || fail "--json lacks $k: $(cat s.json)"
    done
    # Figure 10: N_N, S_mm and max_backward_mm columns, 121 rows from 0 to 600 N
    run sweep --vary N=0:600:5 --out f10.csv
    [ "$(wc -l <f10.csv)" = 123 ] || fail "fig10 rows"
    awk -F, 'NR == 2 { if ($11 != "N_N" || $17 != "S_mm" || $18 != "max_backward_mm") exit 1 }
             NR == 123 { if ($11 != 600) exit 1 }' f10.csv || fail "fig10 columns"
    # Figure 6: finished groups sorted by S with a rank column n
    run sweep --grid paper --sort S --out f6.csv
    [ -e f6-grid.csv ] || fail "fig6 grid file"
    fin=$(awk -F, 'NR > 2 && $15 == 1' f6-grid.csv | wc -l)
    [ "$(($(wc -l <f6.csv) - 2))" = "$fin" ] || fail "fig6 rows: want $fin finished"
    [ "$(sed -n 2p f6.csv | cut -d, -f1,18)" = "n,S_mm" ] || fail "fig6 columns"
    awk -F, 'NR > 2 { if ($1 != NR - 2 || (NR > 3 && $18 + 0 < prev)) exit 1; prev = $18 + 0 }' \
        f6.csv || fail "fig6 not sorted by S with n = 1, 2, ..."
    echo "ok: header, columns, grid order, values, --json, Figure 6 and Figure 10 files"
    ;;
vary)
    # every malformed --vary: exit 2 and one line on stderr naming the problem
    for v in "M0=1:0:0.1" "M0=0.1:1:0" "M0=0.1:1:-0.2" "Q=1:2:1" "M0=1:2" "M0" "=1:2:1" \
        "M0=a:1:0.1" "M0=1:2:3:4" "M0=0:1:0.1" "stop=1:2:1" "M0=1:nan:1" "M0=1:inf:1" \
        "k0=1:1e9:1e-9" "M0=0.1::0.2" "M0=1:2:1 "; do
        "$M" sweep --vary "$v" --out x.csv >out.txt 2>err.txt
        rc=$?
        [ $rc = 2 ] || fail "--vary '$v': exit $rc, want 2"
        [ "$(wc -l <err.txt)" = 1 ] || fail "--vary '$v': stderr is not one line: $(cat err.txt)"
        grep -q "^molesim: " err.txt || fail "--vary '$v': $(cat err.txt)"
        [ -e x.csv ] || [ -e x.csv.part ] && fail "--vary '$v' left a file"
        echo "ok: --vary '$v': $(cat err.txt)"
    done
    "$M" sweep --vary M0=0.1:0.5:0.2 --vary M0=1:2:1 2>err.txt
    [ $? = 2 ] || fail "a key varied twice"
    "$M" sweep --grid paper --vary k0=1:2:1 2>err.txt
    [ $? = 2 ] || fail "--grid paper with k0 varied again"
    for o in "--grid other" "--jobs 0" "--jobs x" "--shard 0/2" "--shard 3/2" "--shard 1" \
        "--sort T --out a.csv" "--sort S"; do
        # shellcheck disable=SC2086
        "$M" sweep $o 2>err.txt >/dev/null
        rc=$?
        [ $rc = 2 ] && [ "$(wc -l <err.txt)" = 1 ] || fail "sweep $o: exit $rc: $(cat err.txt)"
    done
    echo "ok: other bad options refused with exit 2"
    # issue 13 item 9: a typo of a range is refused before its values are allocated (10^7
    # values = 240 MB: under a 300 MB address-space limit the old order said "out of memory").
    # Skipped where the limit does not leave room for molesim itself (sanitizer builds).
    if (ulimit -v 300000 && "$M" sweep --vary gap=13:14:1 >/dev/null 2>&1); then
        (ulimit -v 300000 && "$M" sweep --vary gap=13:1e8:10) >/dev/null 2>err.txt
        rc=$?
        [ $rc = 2 ] && grep -q "at most" err.txt || fail "gap=13:1e8:10: exit $rc: $(cat err.txt)"
        echo "ok: --vary gap=13:1e8:10 refused by its range: $(cat err.txt)"
    else
        echo "skipped: the address-space check (molesim does not start under ulimit -v 300000)"
    fi
    ;;
tamper)
    # issue 13 item 7: a row that is not what this command computed is refused with its line
    # number, in a finished file, in a .part being resumed, and in a shard being merged
    run sweep --vary N=0:600:5 --jobs 1 --out good.csv
    refused() { # refused WHAT LINE: the last molesim run exited 2 naming FILE:LINE
        [ "$rc" = 2 ] || fail "$1: exit $rc, want 2 ($(cat err.txt))"
        [ "$(wc -l <err.txt)" = 1 ] || fail "$1: stderr is not one line: $(cat err.txt)"
        grep -q ":$2: " err.txt || fail "$1: no line $2 in: $(cat err.txt)"
        echo "ok: $1 refused: $(cat err.txt)"
    }
    # line 13 is the row of group 10 (N = 50); field 11 is N_N, 17 S_mm, 21 impacts, 22 crc32c
    edit() { # edit FILE AWK-PROGRAM: rewrites line 13 of a copy of good.csv into FILE
        awk -F, -v OFS=, "NR == 13 { $2 } { print }" good.csv >"$1"
    }
    # the same grid on rk45: its row 10 has this grid's parameters and well-formed numbers
    run sweep --vary N=0:600:5 --engine rk45 --jobs 1 --out rk.csv
    rk=$(sed -n 13p rk.csv)
    [ "$rk" != "$(sed -n 13p good.csv)" ] || fail "rk45 and analytic print the same row 10"
    for e in '$11 = "55"' '$2 = "0.30"' '$17 = "nan"' '$17 = "1e999"' '$17 = "abc"' \
        '$17 = ""' '$17 = " 1"' '$21 = "-1"' '$15 = "2"' '$16 = "exploded"' '$0 = $0 "\r"' \
        '$0 = $0 ",1"' '$17 = "999.999"' '$18 = "-0.5"' '$22 = "00000000"' '$22 = ""' \
        '$22 = substr($22, 2) substr($22, 1, 1)' "\$0 = \"$rk\""; do
        # a finished file of the same command: "already complete" must not trust it
        edit t.csv "$e"
        "$M" sweep --vary N=0:600:5 --jobs 1 --out t.csv >/dev/null 2>err.txt
        rc=$?
        refused "finished file with $e" 13
        # the same row in a .part: resume must not continue after it
        edit t2.csv.part "$e"
        "$M" sweep --vary N=0:600:5 --jobs 1 --out t2.csv >/dev/null 2>err.txt
        rc=$?
        refused "resumed .part with $e" 13
        [ -e t2.csv ] && fail "a tampered .part was completed"
        rm -f t.csv t2.csv.part
    done
    # a well-formed edit of a result is seen by the check, and the message says so
    edit t.csv '$17 = "124.983918326"'
    "$M" sweep --vary N=0:600:5 --jobs 1 --out t.csv >/dev/null 2>err.txt
    rc=$?
    refused "finished file with S_mm set to another row's" 13
    grep -q "does not match its check" err.txt || fail "no check named in: $(cat err.txt)"
    rm -f t.csv
    # merge: a shard with an edited row, and a shard that is only its header (issue 13 item 8)
    run sweep --vary N=0:600:5 --shard 1/2 --out h1.csv
    run sweep --vary N=0:600:5 --shard 2/2 --out h2.csv
    awk -F, -v OFS=, 'NR == 5 { $17 = "99.5" } { print }' h2.csv >h2bad.csv
    "$M" merge h1.csv h2bad.csv --out m.csv 2>err.txt
    rc=$?
    refused "merge of a shard with an edited row" 5
    awk -F, -v OFS=, 'NR == 5 { $11 = "250" } { print }' h2.csv >h2par.csv
    "$M" merge h1.csv h2par.csv --out m.csv 2>err.txt
    rc=$?
    refused "merge of a shard with a changed parameter" 5
    # --sort S reads its grid file with the same checks
    run sweep --vary N=0:600:5 --jobs 1 --out s.csv
    awk -F, -v OFS=, 'NR == 40 { $11 = "7" } { print }' s.csv >sbad.csv
    cp sbad.csv s-grid.csv
    "$M" sweep --vary N=0:600:5 --jobs 1 --sort S --out s.csv 2>err.txt >/dev/null
    rc=$?
    refused "--sort S of a grid file with a changed parameter" 40
    awk -F, -v OFS=, 'NR == 41 { $17 = "500" } { print }' s.csv >s-grid.csv
    "$M" sweep --vary N=0:600:5 --jobs 1 --sort S --out s.csv 2>err.txt >/dev/null
    rc=$?
    refused "--sort S of a grid file with an edited S_mm" 41
    head -2 h2.csv >h2head.csv
    "$M" merge h1.csv h2head.csv --out m.csv 2>err.txt
    rc=$?
    [ $rc = 2 ] && grep -q "0 of the" err.txt || fail "header-only shard: exit $rc: $(cat err.txt)"
    [ -e m.csv ] && fail "a refused merge left m.csv"
    echo "ok: header-only shard refused: $(cat err.txt)"
    # --sort S with no finished group (issue 13 item 8): an empty sorted file, not qsort(NULL)
    run sweep --vary k1=1:2:1 --set t_max=0.001 --sort S --out none.csv
    [ "$(wc -l <none.csv)" = 2 ] || fail "--sort S of no finished group: $(cat none.csv)"
    echo "ok: --sort S with no finished group writes the header only"
    ;;
cancel)
    # INT and TERM: the sweep stops after the rows in hand, says how to continue, dies of the
    # signal (128 + signal for the shell), leaves only whole rows; the rerun completes the bytes
    run sweep $SMALL --jobs 2 --out full.csv
    for sig in TERM INT; do
        done_ok=0
        for delay in 0.4 0.2 0.1; do
            rm -f c.csv c.csv.part
            "$M" sweep $SMALL --jobs 2 --out c.csv >/dev/null 2>err.txt &
            pid=$!
            sleep $delay
            kill -$sig $pid 2>/dev/null
            wait $pid
            rc=$?
            [ -e c.csv ] && continue
            case $sig in TERM) want=143 ;; INT) want=130 ;; esac
            [ $rc = $want ] || fail "$sig: exit $rc, want $want ($(cat err.txt))"
            grep -q "interrupted; the rows so far are kept" err.txt || fail "$sig: $(cat err.txt)"
            [ "$(tail -c 1 c.csv.part | od -An -c | tr -d ' ')" = '\n' ] ||
                fail "$sig: the .part ends inside a row"
            rows=$(($(wc -l <c.csv.part) - 2))
            run sweep $SMALL --jobs 2 --out c.csv
            same full.csv c.csv "SIG$sig after $delay s ($rows whole rows kept), then resume"
            done_ok=1
            break
        done
        [ $done_ok = 1 ] || fail "could not interrupt a run with $sig (every run finished first)"
    done
    ;;
*)
    fail "unknown case $CASE"
    ;;
esac
