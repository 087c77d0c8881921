# Timing helpers of the bench scripts (sourced):
#   seconds CMD ARGS...   the wall time of one run of CMD (its output discarded), in seconds
#   median X1 X2 ...      the median of the numbers (the mean of the middle two for an even count)
seconds() { local t0 t1; t0=$(date +%s.%N); "$@" > /dev/null 2>&1; t1=$(date +%s.%N); echo "$t1 - $t0" | bc -l; }
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
