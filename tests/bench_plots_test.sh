#!/bin/bash
# What `mrt bench` hands to gnuplot draws the columns it says: the error plots take total_ms
# and rel_rmse from relight.csv by their header (they once drew reconstruct_ms against
# total_p90_ms when columns were added), and the Pareto front comes from pareto.csv, each
# level's rows in order of time, so that it is one line.
# Usage: bench_plots_test.sh BENCH_OUTPUT_DIR (the bench.quick test's --out)
set -u
dir="$1"
for f in relight.csv pareto.csv plots.gp; do
    [ -s "$dir/$f" ] || { echo "FAIL: $dir/$f is missing or empty"; exit 1; }
done
column() { # file, name: the 1-based index of the column with that header
    head -1 "$1" | tr ',' '\n' | grep -nx "$2" | cut -d: -f1
}
time=$(column "$dir/relight.csv" total_ms)
rmse=$(column "$dir/relight.csv" rel_rmse)
[ -n "$time" ] && [ -n "$rmse" ] || { echo "FAIL: relight.csv has no total_ms or rel_rmse"; exit 1; }
plots=$(grep -c "relight.csv' using .* ? \\\$$time : 1/0):$rmse with points" "$dir/plots.gp")
levels=$(grep -c "_error_vs_time.png'" "$dir/plots.gp")
[ "$levels" -gt 0 ] && [ "$plots" -eq "$levels" ] ||
    { echo "FAIL: $plots of $levels error plots draw \$$time against $rmse"; exit 1; }
ptime=$(column "$dir/pareto.csv" total_ms)
prmse=$(column "$dir/pareto.csv" rel_rmse)
[ "$(grep -c "pareto.csv' using .* ? \\\$$ptime : 1/0):$prmse with linespoints" "$dir/plots.gp")" -eq "$levels" ] ||
    { echo "FAIL: the Pareto fronts are not drawn from pareto.csv's total_ms and rel_rmse"; exit 1; }
# Each level's rows are together and in order of time, and none is slower and less accurate
# than another of its level's (a front falls in error as it rises in time).
awk -F, -v t="$ptime" -v e="$prmse" 'NR > 1 {
    if ($1 == level && ($t + 0 < time || $e + 0 > error)) { print "FAIL: pareto.csv row " NR " (" $0 ")"; bad = 1 }
    if ($1 != level && seen[$1]++) { print "FAIL: level " $1 " comes twice"; bad = 1 }
    level = $1; time = $t + 0; error = $e + 0
} END { exit bad }' "$dir/pareto.csv" || exit 1
rows=$(($(wc -l <"$dir/pareto.csv") - 1))
[ "$rows" -ge "$levels" ] || { echo "FAIL: $rows front rows for $levels levels"; exit 1; }
# Every row of every CSV has its header's number of fields (a comma inside quotes is not a
# separator: "place a module, undo"). The latency rows once put all their stage times into
# one quoted field.
for csv in "$dir"/*.csv; do
    awk -v file="$(basename "$csv")" '{
        n = 1; quoted = 0
        for (i = 1; i <= length($0); ++i) {
            c = substr($0, i, 1)
            if (c == "\"") quoted = !quoted
            else if (c == "," && !quoted) ++n
        }
        if (NR == 1) want = n
        else if (n != want) { print "FAIL: " file " row " NR " has " n " fields, the header " want; bad = 1 }
    } END { exit bad }' "$csv" || exit 1
done
# Every configuration measures its light probes against the reference: at the default
# tessellation every row that exchanges light (depth > 0) has both probe errors, each a
# number in (0, 0.5) (the quick run's are 0.04 to 0.36), and an update time.
res=$(column "$dir/relight.csv" resolution)
depth=$(column "$dir/relight.csv" depth)
probed=$(awk -F, -v r="$res" -v d="$depth" \
    -v c1="$(column "$dir/relight.csv" probe_rel_rmse)" -v c2="$(column "$dir/relight.csv" probe_ms)" \
    -v c3="$(column "$dir/relight.csv" probe_basis_rel_rmse)" -v c4="$(column "$dir/relight.csv" probe_basis_ms)" '
    NR > 1 && $r == 8 && $d > 0 {
        if (!($c1 > 0 && $c1 < 0.5 && $c3 > 0 && $c3 < 0.5 && $c2 > 0 && $c4 > 0)) {
            print "FAIL: relight.csv row " NR " probe columns: " $c1 ", " $c2 ", " $c3 ", " $c4 > "/dev/stderr"; bad = 1
        }
        ++n
    } END { print n + 0; exit bad }' "$dir/relight.csv") || exit 1
[ "$probed" -gt 0 ] || { echo "FAIL: no row with probe errors"; exit 1; }
echo "PASS: $levels error plots, $rows Pareto rows, every CSV row as wide as its header, $probed rows with probe errors"
