# Shell helpers of the integration tests (sourced), as itest.c has them for C.
# itest_domain: sets $domain to a DDS domain id of this run's own, by the
# lock files itest_domain() in itest.c takes (/tmp/fp-test-domain-N.lock,
# N in 100..230), held on descriptor 9 until this script and every child
# it starts have exited.  Returns 1 when every id is taken.
itest_domain() {
  domain=""
  local d lock
  for d in $(seq 100 230); do
    lock=/tmp/fp-test-domain-$d.lock
    [ -e "$lock" ] || : >>"$lock" || continue
    exec 9<"$lock" || continue
    if flock -n 9; then domain=$d; return 0; fi
    exec 9<&-
  done
  return 1
}
# itest_loopback: CYCLONEDDS_URI for this script and its children as
# itest_loopback() in itest.c sets it: interface lo, no multicast, the peer
# 127.0.0.1, participant index auto.
itest_loopback() {
  export CYCLONEDDS_URI='<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'
}
# itest_skip MESSAGE: exit 77 (CTest's SKIP_RETURN_CODE), or fail (exit 1)
# when FP_REQUIRE_ALL=1 (tools/test as root), as harness_skip does.
itest_skip() {
  if [ "${FP_REQUIRE_ALL:-}" = 1 ]; then
    echo "FAIL (FP_REQUIRE_ALL=1, may not skip): $*" >&2
    exit 1
  fi
  echo "SKIP: $*"
  exit 77
}
