# Sourced by sweep.sh and preset.sh: `spectrum_row FILE SETTLE [relaxed JITTER]` runs the
# step map (target/release/examples/step_map_spectrum, built by the caller) and prints
# "largest |μ|,its arg,modes above 1,the leading mode's share on the surface".
spectrum_row() {
  local text
  text=$(target/release/examples/step_map_spectrum "$1" "$2" 1e-6 "${3:-no}" "${4:-0}" 2>&1)
  local lead
  lead=$(echo "$text" | grep -m1 -E '^  \|μ\| =')
  printf '%s,%s,%s,%s\n' \
    "$(echo "$lead" | awk '{print $3}')" \
    "$(echo "$lead" | awk '{print $6}')" \
    "$(echo "$text" | grep -E 'eigenvalues have' | awk '{print $1}')" \
    "$(echo "$text" | grep -E 'weight on the' | sed -E 's/.*particles ([0-9.]+),.*/\1/')"
}
