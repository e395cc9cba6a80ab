# GitHub Actions workflow gating a repository on impswitch: copy it to
# .github/workflows/impswitch.yml and gate.sh (next to this file) to ci/gate.sh of your repository.
#
# Every push and pull request: the sliding check of each scenario and the re-check of its stored
# certificate (`ci/gate.sh SCENARIO CERT.json`, no solver: about a second per scenario, with or
# without numba's cache: a one-shot run is interpreted, see docs/guide/ci.md). Store each
# certificate once, on your machine, and commit it next to its scenario:
#
#   ci/gate.sh --store scenarios/my_robot.toml scenarios/my_robot.cert.json
#   git add scenarios/my_robot.cert.json
#
# and again whenever the scenario changes (verify then exits 3, cannot decide: the stored certificate
# no longer covers it). A job fails on any non-zero exit code of gate.sh: 1 a check failed
# (a sliding regime, a certificate that was edited), 2 bad input
# (a typo in the scenario, a missing certificate), 3 could not decide (the certificate does
# not cover the scenario, the run or the solver failed).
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
  # impedance-switching is not on the package index: install it from its repository, pinned to a
  # commit (OWNER: where the repository lives; COMMIT: a full commit hash, or a tag). A branch name
  # would pin nothing. To upgrade, change COMMIT (the cache below follows it).
  IMPSWITCH_PACKAGE: "impedance-switching @ git+https://github.com/OWNER/impedance-switching@COMMIT"
  # The installed environment and numba's cache of the compiled engine, cached between runs: numba
  # checks its cache against the source files' modification times, so the environment that holds
  # them is cached with it. A miss costs the install, and the compile of whatever compiles (a long
  # loop, a sweep; the gate compiles nothing: see docs/guide/ci.md).
  IMPSWITCH_HOME: ${{ github.workspace }}/.impswitch
  NUMBA_CACHE_DIR: ${{ github.workspace }}/.impswitch/numba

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
        id: python
        with:
          python-version: "3.12"
      - name: Restore impswitch and its compiled engine
        id: cache
        uses: actions/cache@v4
        with:
          path: ${{ env.IMPSWITCH_HOME }}
          key: impswitch-${{ runner.os }}-py${{ steps.python.outputs.python-version }}-${{ env.IMPSWITCH_PACKAGE }}
      - name: Install impswitch (on a cache miss)
        if: steps.cache.outputs.cache-hit != 'true'
        run: python -m venv "$IMPSWITCH_HOME/venv" && "$IMPSWITCH_HOME/venv/bin/python" -m pip install "$IMPSWITCH_PACKAGE"
      - name: Put impswitch on the PATH
        run: echo "$IMPSWITCH_HOME/venv/bin" >> "$GITHUB_PATH"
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
        id: python
        with:
          python-version: "3.12"
      - name: Restore impswitch and its compiled engine
        id: cache
        uses: actions/cache@v4
        with:
          path: ${{ env.IMPSWITCH_HOME }}
          key: impswitch-${{ runner.os }}-py${{ steps.python.outputs.python-version }}-${{ env.IMPSWITCH_PACKAGE }}
      - name: Install impswitch (on a cache miss)
        if: steps.cache.outputs.cache-hit != 'true'
        run: python -m venv "$IMPSWITCH_HOME/venv" && "$IMPSWITCH_HOME/venv/bin/python" -m pip install "$IMPSWITCH_PACKAGE"
      - name: Put impswitch on the PATH
        run: echo "$IMPSWITCH_HOME/venv/bin" >> "$GITHUB_PATH"
      - name: Certify afresh (0 certified, 1 not, 2 bad input, 3 solver failure or out of scope)
        run: impswitch certify "${{ matrix.scenario }}" --json "$RUNNER_TEMP/cert.json"
