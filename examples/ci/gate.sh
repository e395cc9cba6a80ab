#!/usr/bin/env bash
# Gate a CI job on a scenario: its sliding check and its stored stability certificate.
#
#   gate.sh SCENARIO CERT.json          every CI run: `impswitch sliding`, then `impswitch verify`
#                                       of the stored certificate against SCENARIO (no solver; about 2 s once
#                                       the engine is compiled: docs/guide/ci.md)
#   gate.sh --store SCENARIO CERT.json  once, on your machine: `impswitch certify` writes CERT.json
#                                       (LMI search with cvxpy + Clarabel, seconds to minutes), which is
#                                       then verified like every run; commit CERT.json with the scenario
#
# SCENARIO is a TOML file or example:NAME. The CLI is "$IMPSWITCH" (default `impswitch`; in a
# source checkout without installing, IMPSWITCH="python -m analysis.cli").
#
# Why store the certificate instead of certifying on every run: `certify` needs the solver, takes
# long and its floating-point search may differ between solver versions; `verify` re-checks the
# stored certificate in rational arithmetic, rebuilt from the model, in under a second, and fails
# when the certificate was edited (tampered) or no longer covers the scenario (the scenario was
# changed after the certificate was stored: run `gate.sh --store` again and commit the new one).
#
# Exit codes: the same for every impswitch command, and for this script, which runs every step and
# exits with the first non-zero code:
#   0  pass          sliding: no sliding regime; certify: certified and exactly verified;
#                    verify: the certificate is verified and covers SCENARIO
#   1  check failed  sliding: a sliding regime occurs; certify: infeasible or not stable;
#                    verify: NOT verified (a document that fails its own exact re-check)
#   2  bad input     one line on stderr naming the field: a typo in the scenario, a missing or
#                    unreadable certificate, a file that is not a certificate (or of an unknown or
#                    no "format": certify again), a wrong argument
#   3  cannot decide sliding: the run failed (e.g. an accumulation of events); certify: the solver
#                    failed, or the scenario is outside what a certificate covers; verify:
#                    "cannot decide: the certificate is valid; it does not cover SCENARIO"
#                    (with every differing field: certify again)
# A scenario that slides on purpose (e.g. `sliding = "allow"` as in Fig. 10) exits 1 from `sliding`
# by design: gate it on `certify`/`verify` only (SKIP_SLIDING=1).
set -u -o pipefail

usage() { echo "usage: gate.sh [--store] SCENARIO CERT.json" >&2; exit 2; }
store=0
if [ "${1:-}" = "--store" ]; then store=1; shift; fi
[ $# -eq 2 ] || usage
scenario=$1
cert=$2
read -r -a impswitch <<< "${IMPSWITCH:-impswitch}"  # a command of several words is split here

status=0
step() {  # run one impswitch command; remember the first non-zero exit code
  echo "+ ${impswitch[*]} $*"
  "${impswitch[@]}" "$@"
  local code=$?
  case $code in
    0) echo "gate: $1: pass" ;;
    1) echo "gate: $1: check FAILED (exit 1)" ;;
    2) echo "gate: $1: bad input (exit 2)" ;;
    3) echo "gate: $1: cannot decide (exit 3)" ;;
    *) echo "gate: $1: exit $code" ;;
  esac
  if [ "$status" -eq 0 ] && [ "$code" -ne 0 ]; then status=$code; fi
  return "$code"
}

if [ "${SKIP_SLIDING:-0}" != 1 ]; then
  step sliding "$scenario"
fi
if [ "$store" -eq 1 ]; then
  # --overwrite: storing replaces an earlier certificate on purpose. certify also records CERT.json
  # in .impswitch-manifest.json of its directory (verify does not need it).
  step certify "$scenario" --json "$cert" --overwrite || { echo "gate: no certificate stored" >&2; exit "$status"; }
  echo "gate: stored $cert: commit it (git add $cert)"
elif [ ! -f "$cert" ]; then
  echo "gate: error: CERT: no stored certificate '$cert'; run 'gate.sh --store $scenario $cert' once and commit it" >&2
  [ "$status" -ne 0 ] || status=2
  exit "$status"
fi
step verify "$cert" "$scenario"
exit "$status"
