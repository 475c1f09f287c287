# Sourced by make soak's two halves (tools/soak.sh on the host, tools/soak_can_guest.sh in the
# VM's busybox sh), so plain POSIX sh. soak_rss PID: "SECONDS_SINCE_START RSS_KB" every 10 s while
# PID lives, on stdout; soak_report.py fits the slope per hour to these lines.
soak_rss() {
  _t0=$(date +%s)
  while kill -0 "$1" 2>/dev/null; do
    echo "$(($(date +%s) - _t0)) $(awk '/^VmRSS/ {print $2}' "/proc/$1/status" 2>/dev/null)"
    sleep 10
  done
}
