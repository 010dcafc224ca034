#!/usr/bin/env bash
# Start N explorer processes on loopback and nginx in front of them (docs/hosting.md).
#
#   deploy/run.sh                      # 2 explorers on 127.0.0.1:5101-5102, nginx on :8080
#   EXPLORERS=4 PORT=80 deploy/run.sh  # 4 explorers, nginx on port 80
#
# Settings (environment): EXPLORERS (number of explorer processes, default 2), PORT (nginx's
# port, default 8080), BASE_PORT (first explorer port, default 5101), ORIGIN (host:port the
# browsers use, default localhost:$PORT), PREFIX (nginx's directory for its config, pid and
# logs, default a new temporary directory), NGINX (the binary, default nginx on PATH or
# /usr/sbin/nginx), PANEL (default panel on PATH).  The SEGCORE_EXPLORER_* settings pass
# through to each explorer.  nginx runs in the foreground as the calling user; Ctrl-C (or
# SIGTERM) stops it and the explorers.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(dirname "$HERE")"
EXPLORERS="${EXPLORERS:-2}"
PORT="${PORT:-8080}"
BASE_PORT="${BASE_PORT:-5101}"
ORIGIN="${ORIGIN:-localhost:$PORT}"
PREFIX="${PREFIX:-$(mktemp -d -t segcore-nginx.XXXXXX)}"
PANEL="${PANEL:-panel}"
NGINX="${NGINX:-$(command -v nginx || echo /usr/sbin/nginx)}"

for v in EXPLORERS PORT BASE_PORT; do
  if ! [[ "${!v}" =~ ^[0-9]+$ ]] || (( ${!v} < 1 || ${!v} > 65535 )); then
    echo "run.sh: $v must be an integer in [1, 65535], got '${!v}'" >&2; exit 2
  fi
done
if (( EXPLORERS > 64 )); then
  echo "run.sh: EXPLORERS must be an integer in [1, 64], got '$EXPLORERS'" >&2; exit 2
fi
if [[ ! -x "$NGINX" ]]; then
  echo "run.sh: nginx not found (apt-get install nginx-light, or set NGINX)" >&2; exit 2
fi

mkdir -p "$PREFIX"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap cleanup EXIT
trap 'exit 0' INT TERM

upstreams=""
for ((i = 0; i < EXPLORERS; i++)); do
  p=$((BASE_PORT + i))
  (cd "$ROOT" && exec "$PANEL" serve app --address 127.0.0.1 --port "$p" --liveness --setup app/security.py \
      --allow-websocket-origin "$ORIGIN" --use-xheaders --warm \
      --check-unused-sessions 2000 --unused-session-lifetime 10000) \
      >"$PREFIX/explorer-$p.log" 2>&1 &
  pids+=("$!")
  upstreams+="        server 127.0.0.1:$p max_fails=0;"$'\n'
done

sed -e "s|@LISTEN@|$PORT|" -e "s|@PREFIX@|$PREFIX|g" "$HERE/nginx.conf.template" \
  | awk -v ups="$upstreams" '{ if ($0 == "@UPSTREAMS@") printf "%s", ups; else print }' \
  >"$PREFIX/nginx.conf"
"$NGINX" -t -q -p "$PREFIX" -c "$PREFIX/nginx.conf" -g 'daemon off;'
echo "run.sh: $EXPLORERS explorer(s) on 127.0.0.1:$BASE_PORT.., nginx on :$PORT, files in $PREFIX"
"$NGINX" -p "$PREFIX" -c "$PREFIX/nginx.conf" -g 'daemon off;' &
pids+=("$!")
wait "${pids[-1]}"
