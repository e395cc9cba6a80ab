# GitHub Actions workflow gating a repository on impswitch: copy it to
# .github/workflows/impswitch.yml and gate.sh (next to this file) to ci/gate.sh of your repository.
#
# Every push and pull request: the sliding check of each scenario and the re-check of its stored
# certificate (`ci/gate.sh SCENARIO CERT.json`: a few seconds per scenario, no solver). Store each
# certificate once, on your machine, and commit it next to its scenario:
#
#   ci/gate.sh --store scenarios/my_robot.toml scenarios/my_robot.cert.json
#   git add scenarios/my_robot.cert.json
#
# and again whenever the scenario changes (verify then fails with exit 1: the stored certificate
# no longer covers it). A job fails on any non-zero exit code of gate.sh: 1 a check failed
# (a sliding regime, a certificate that is edited or does not cover the scenario), 2 bad input
# (a typo in the scenario, a missing certificate), 3 could not decide (the run or the solver failed).
# The weekly job certifies every scenario afresh, to see that the current solver still finds the
# certificate (nothing is written to the repository).
name: impswitch

on:
  push:
  pull_request:
  schedule:
    - cron: "0 4 * * 1"   # Mondays 04:00 UTC: re-certify
  workflow_dispatch:

env:
  # What to install: the package from a checkout of it, a git URL or an index, e.g.
  # "impedance-switching @ git+https://github.com/OWNER/impedance-switching".
  IMPSWITCH_PACKAGE: impedance-switching

jobs:
  gate:
    runs-on: ubuntu-latest
    strategy:
      fail-fast: false
      matrix:
        include:                      # your scenario files, each with its stored certificate
          - scenario: scenarios/my_robot.toml
            cert: scenarios/my_robot.cert.json
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.12"
      - name: Install impswitch
        run: python -m pip install "$IMPSWITCH_PACKAGE"
      - name: Sliding check and stored certificate
        run: bash ci/gate.sh "${{ matrix.scenario }}" "${{ matrix.cert }}"

  recertify:
    if: github.event_name == 'schedule' || github.event_name == 'workflow_dispatch'
    runs-on: ubuntu-latest
    strategy:
      fail-fast: false
      matrix:
        scenario:
          - scenarios/my_robot.toml
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.12"
      - name: Install impswitch
        run: python -m pip install "$IMPSWITCH_PACKAGE"
      - name: Certify afresh (0 certified, 1 not, 2 bad input, 3 solver failure or out of scope)
        run: impswitch certify "${{ matrix.scenario }}" --json "$RUNNER_TEMP/cert.json"
