# Shared by tests/deploy/*.sh and scripts/package.sh: one PASS/FAIL line per check, a summary.
# check NAME CMD...   runs CMD (output to $DEPLOY_LOG/NAME.log); PASS when it exits 0.
DEPLOY_LOG=${DEPLOY_LOG:-$(mktemp -d /tmp/edgegrasp-deploy-log.XXXXXX)}
mkdir -p "$DEPLOY_LOG"
: "${DEPLOY_PASSED:=0}" "${DEPLOY_FAILED:=0}"
check() {
  local name=$1; shift
  local t0=$SECONDS
  if "$@" >"$DEPLOY_LOG/$name.log" 2>&1; then
    DEPLOY_PASSED=$((DEPLOY_PASSED + 1)); printf 'PASS %s (%ss)\n' "$name" $((SECONDS - t0))
  else
    DEPLOY_FAILED=$((DEPLOY_FAILED + 1)); printf 'FAIL %s (%ss; %s)\n' "$name" $((SECONDS - t0)) "$DEPLOY_LOG/$name.log"
    sed 's/^/    | /' "$DEPLOY_LOG/$name.log" | tail -n 15
  fi
}
summary() {
  echo "$DEPLOY_PASSED passed, $DEPLOY_FAILED failed"
  [ "$DEPLOY_FAILED" -eq 0 ]
}
# expect_fail CMD...: succeeds only when CMD fails (negative checks).
expect_fail() { if "$@"; then echo "expected a failure, got success"; return 1; fi; return 0; }
