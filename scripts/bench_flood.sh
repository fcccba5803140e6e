# Flooder plus victim in rounds (issue 13 §2); sourced by scripts/bench_server.sh with FLOOD_ONLY=1
# once the server runs, missions acme/m1 and victim/m1 are READY and $TMP/heading.lua exists.
#
# Each round, for each server binary (HITCHHIKED_BEFORE first when set, then the one under test)
# and each query rate (FLOOD_RATES, default "200 0": hitchhiked's default 200/s burst 400, and no
# rate limit), the server is restarted on the same data dir with its default per-key budget and
# then:
#   - the victim (operator "victim", its own mission) asks ComputeHeading one call at a time,
#     paced at one call per VICTIM_INTERVAL_MS (10) ms, for VICTIM_S (6) s over gRPC (load_gen
#     --concurrency 1 --interval-ms) and then over REST (wrk -t1 -c1 with a Lua delay()), alone;
#   - operator acme floods (wrk -t2 -c200 REST and load_gen --concurrency 64 gRPC, together, as
#     fast as the server answers) and the victim runs the same two measurements during the flood.
# The victim's p50/p99 and non-OK count, and the flooder's answers, are printed per round; at the
# end the median over the FLOOD_ROUNDS (3) rounds of each figure.
# Env: FLOOD_ROUNDS, FLOOD_RATES, VICTIM_S, VICTIM_INTERVAL_MS, HITCHHIKED_BEFORE (a server binary
# to compare against, e.g. a copy built at main), FLOOD_EXTRA_FLAGS (more hitchhiked flags, for
# every binary), AFTER_FLAGS (hitchhiked flags for the binary under test only), FLOOD_NICE (nice
# value of the two flooder processes, default 0: 19 keeps them from taking the victim's and the
# server's CPU, to tell the server's scheduling from the machine's CPU saturation), FLOOD_CPUS
# (a taskset CPU list for the two flooder processes, e.g. 1: the flood on one core only; with
# SERVER_CPUS, e.g. 0, of bench_server.sh the server then has a core the flood does not use).

FLOOD_ROUNDS=${FLOOD_ROUNDS:-3}
flood_run() {  # command...: runs it niced and pinned as FLOOD_NICE / FLOOD_CPUS say
  if [[ -n ${FLOOD_CPUS:-} ]]; then
    nice -n "${FLOOD_NICE:-0}" taskset -c "$FLOOD_CPUS" "$@"
  else
    nice -n "${FLOOD_NICE:-0}" "$@"
  fi
}
FLOOD_RATES=${FLOOD_RATES:-"200 0"}
VICTIM_S=${VICTIM_S:-6}
VICTIM_INTERVAL_MS=${VICTIM_INTERVAL_MS:-10}

cat >"$TMP/victim_paced.lua" <<LUA
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
wrk.headers["authorization"] = "Bearer $VKEY"
wrk.body = '{"position":{"lon_deg":$LON,"lat_deg":$LAT},"time":"$TIME"}'
function delay() return $VICTIM_INTERVAL_MS end
LUA

# wrk's "  99%   2.34ms" -> milliseconds.
wrk_ms() {  # $1 = percentile label (50%, 99%), stdin = wrk --latency output
  awk -v p="$1" '$1 == p {
    v = $2; u = v; sub(/[0-9.]+/, "", u); sub(/[a-z]+$/, "", v);
    f = (u == "us") ? 0.001 : (u == "ms") ? 1 : (u == "s") ? 1000 : (u == "m") ? 60000 : 1;
    printf "%.3f", v * f; exit }'
}

# One line: "p50 p99 bad calls" (bad = non-OK answers).
victim_grpc_paced() {
  local out
  out=$("$LG" --server "127.0.0.1:$G" --api-key "$VKEY" --mission "$VM" --lon $LON --lat $LAT \
    --time $TIME --jitter-deg $JITTER --concurrency 1 --channels 1 --duration-s "$VICTIM_S" \
    --warmup-s 0.5 --interval-ms "$VICTIM_INTERVAL_MS" 2>/dev/null)
  echo "$(grep -o 'p50_ms=[0-9.]*' <<<"$out" | cut -d= -f2)" \
    "$(grep -o 'p99_ms=[0-9.]*' <<<"$out" | cut -d= -f2)" \
    "$(grep -o 'errors=[0-9]*' <<<"$out" | cut -d= -f2)" \
    "$(grep -o 'calls=[0-9]*' <<<"$out" | cut -d= -f2)"
}
victim_rest_paced() {
  local out bad calls
  out=$(wrk -t1 -c1 -d"${VICTIM_S}s" --latency --timeout 10s -s "$TMP/victim_paced.lua" \
    "http://127.0.0.1:$P/v1/$VM:computeHeading")
  bad=$(grep -o 'Non-2xx or 3xx responses: [0-9]*' <<<"$out" | grep -o '[0-9]*$' || true)
  calls=$(grep -o '[0-9]* requests in' <<<"$out" | cut -d' ' -f1)
  echo "$(wrk_ms 50% <<<"$out") $(wrk_ms 99% <<<"$out") ${bad:-0} ${calls:-0}"
}

# The server's own view of ComputeHeading (hh_request_duration_seconds, all keys: the time inside
# Pipeline::Call, so no queueing): "p50<=X p99<=Y ms" from the histogram buckets of `transport`.
server_quantiles() {  # $1 = grpc|http, stdin = /metrics
  grep "^hh_request_duration_seconds_bucket{.*transport=\"$1\".*method=\"ComputeHeading\"" |
    sed 's/.*le="\([^"]*\)".* \([0-9.e+]*\)$/\1 \2/' | sed 's/^+Inf/1e9/' | sort -g |
    awk '{le[NR] = $1; c[NR] = $2} END {
      if (NR == 0 || c[NR] == 0) { print "-"; exit }
      for (i = 1; i <= NR; i++) if (!a && c[i] >= 0.5 * c[NR]) a = le[i];
      for (i = 1; i <= NR; i++) if (!b && c[i] >= 0.99 * c[NR]) b = le[i];
      printf "p50<=%g p99<=%g ms (%d calls)", a * 1000, b * 1000, c[NR] }'
}

median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR] = $1} END {
  if (NR == 0) { print "-"; exit } print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2 }'; }

declare -A FL  # FL[label|rate|what] = space-separated values over rounds
flood_bins=()
[[ -z ${HITCHHIKED_BEFORE:-} ]] || flood_bins+=("before=$HITCHHIKED_BEFORE")
flood_bins+=("after=$D_BIN")
[[ -z ${AFTER_FLAGS:-} ]] || echo "   flags of 'after': $AFTER_FLAGS"
echo "== flooder plus victim, $FLOOD_ROUNDS rounds: victim paced 1 call / ${VICTIM_INTERVAL_MS} ms" \
  "for ${VICTIM_S} s per measurement; flooder acme: wrk -t2 -c200 REST + load_gen c64 gRPC" \
  "(nice ${FLOOD_NICE:-0}, CPUs ${FLOOD_CPUS:-all}; server CPUs ${SERVER_CPUS:-all})"
echo "   binaries: ${flood_bins[*]}; query rates: $FLOOD_RATES; load average: $(cut -d' ' -f1-3 /proc/loadavg)"
for round in $(seq "$FLOOD_ROUNDS"); do
  for bin in "${flood_bins[@]}"; do
    label=${bin%%=*}
    for rate in $FLOOD_RATES; do
      # shellcheck disable=SC2086
      SERVER_BIN=${bin#*=} RATE_QUERY=$rate restart_server --rate-query-burst $((rate * 2)) \
        ${FLOOD_EXTRA_FLAGS:-} $([[ $label == after ]] && echo "${AFTER_FLAGS:-}") >/dev/null
      k="$label|$rate"
      read -r p50 p99 bad n < <(victim_grpc_paced)
      FL[$k|grpc_alone_p50]+=" $p50" FL[$k|grpc_alone_p99]+=" $p99"
      ga="gRPC p50 $p50 p99 $p99 ms, $bad/$n not OK"
      read -r p50 p99 bad n < <(victim_rest_paced)
      FL[$k|rest_alone_p50]+=" $p50" FL[$k|rest_alone_p99]+=" $p99"
      ra="REST p50 $p50 p99 $p99 ms, $bad/$n not 2xx"
      flood_s=$((2 * VICTIM_S + 5))
      flood_run wrk -t2 -c200 -d"${flood_s}s" --timeout 10s -s "$TMP/heading.lua" "$URL" \
        >"$TMP/flood_rest.txt" &
      fr=$!
      flood_run "$LG" --server "127.0.0.1:$G" --api-key "$KEY" --mission "$M" \
        --lon $LON --lat $LAT --time $TIME --jitter-deg $JITTER --concurrency 64 --channels "$CHANNELS" \
        --duration-s "$((flood_s - 2))" --warmup-s 1 >"$TMP/flood_grpc.txt" 2>/dev/null &
      fg=$!
      sleep 2
      read -r p50 p99 bad n < <(victim_grpc_paced)
      FL[$k|grpc_flood_p50]+=" $p50" FL[$k|grpc_flood_p99]+=" $p99" FL[$k|grpc_flood_bad]+=" $bad"
      gf="gRPC p50 $p50 p99 $p99 ms, $bad/$n not OK"
      read -r p50 p99 bad n < <(victim_rest_paced)
      FL[$k|rest_flood_p50]+=" $p50" FL[$k|rest_flood_p99]+=" $p99" FL[$k|rest_flood_bad]+=" $bad"
      rf="REST p50 $p50 p99 $p99 ms, $bad/$n not 2xx"
      wait "$fr" "$fg"
      echo "-- round $round, $label, rate $rate/s: victim alone: $ga; $ra"
      echo "   victim during the flood: $gf; $rf"
      echo "   flooder gRPC: $(grep -o 'qps=[0-9]*\|calls=[0-9]*\|errors=[0-9]*' "$TMP/flood_grpc.txt" |
        tr '\n' ' ')REST: $(grep -E "Requests/sec|Non-2xx|Socket errors" "$TMP/flood_rest.txt" |
        tr -s ' \n' ' ')"
      m=$(curl -s "localhost:$P/metrics")
      echo "   ComputeHeading inside Pipeline::Call, all keys, since the restart: gRPC" \
        "$(server_quantiles grpc <<<"$m"); REST $(server_quantiles http <<<"$m")"
      echo "   REST connections parked since the restart: $(grep '^hh_http_parks ' <<<"$m" |
        cut -d' ' -f2)"
      echo "   load average $(cut -d' ' -f1-3 /proc/loadavg)"
    done
  done
done
echo "== victim medians over $FLOOD_ROUNDS rounds (ms)"
printf '%-8s %-6s | %-21s | %-21s | %-21s | %-21s\n' binary rate "gRPC alone p50/p99" \
  "gRPC flood p50/p99" "REST alone p50/p99" "REST flood p50/p99"
for bin in "${flood_bins[@]}"; do
  label=${bin%%=*}
  for rate in $FLOOD_RATES; do
    k="$label|$rate"
    row=()
    for w in grpc_alone grpc_flood rest_alone rest_flood; do
      row+=("$(median <<<"${FL[$k|${w}_p50]}") / $(median <<<"${FL[$k|${w}_p99]}")")
    done
    printf '%-8s %-6s | %-21s | %-21s | %-21s | %-21s\n' "$label" "$rate" "${row[@]}"
  done
done
