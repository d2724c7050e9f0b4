# Stages with elapsed times, for scripts/demo, scripts/test and scripts/test-python (sourced).
#
#   stage "cargo fmt --check"     # ends the previous stage (prints its time), starts this one
#   ...
#   stages_summary                # ends the last stage; one line per stage and the total
#
# Nested scripts (scripts/test runs scripts/test-python) indent their stages under the caller's.

_stages_t0=$SECONDS
_stage_name=""
_stage_t0=0
_stage_lines=()
_stage_indent="${EPICYCLE_STAGE_INDENT:-}"
export EPICYCLE_STAGE_INDENT="$_stage_indent  "

_stage_clock() {
  local s=$1
  printf '%d:%02d' $((s / 60)) $((s % 60))
}

stage_end() {
  if [ -n "$_stage_name" ]; then
    local took=$((SECONDS - _stage_t0))
    echo "${_stage_indent}   ... $_stage_name: done in $(_stage_clock $took)"
    _stage_lines+=("$(printf '%s  %6s  %s' "$_stage_indent" "$(_stage_clock $took)" "$_stage_name")")
    _stage_name=""
  fi
}

stage() {
  stage_end
  _stage_name="$1"
  _stage_t0=$SECONDS
  echo
  echo "${_stage_indent}== $1   [$(_stage_clock $((SECONDS - _stages_t0))) elapsed]"
}

stages_summary() {
  stage_end
  echo
  echo "${_stage_indent}stages (minutes:seconds):"
  printf '%s\n' "${_stage_lines[@]}"
  echo "${_stage_indent}  $(printf '%6s' "$(_stage_clock $((SECONDS - _stages_t0)))")  total"
}

# A failing stage says which one and how long it had run, before set -e ends the script.
trap '[ -n "$_stage_name" ] && echo "${_stage_indent}!! $_stage_name failed after $(_stage_clock $((SECONDS - _stage_t0)))" >&2' ERR
