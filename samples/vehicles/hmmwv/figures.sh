#!/bin/sh
# Draws the thesis's vehicle figures (Figs. 59-62, 66-69) from the runs of the three
# variants, each quantity of all three on one PNG:
#
#   samples/vehicles/hmmwv/figures.sh DIR OUT [SUFFIX]
#
# reads DIR/brush.mcap, DIR/pneumatic$SUFFIX.mcap and DIR/airless$SUFFIX.mcap (written by
# `icada run samples/vehicles/hmmwv/VARIANT.toml --lowpass 3.33 -o DIR/VARIANT.mcap`) and
# writes OUT/hmmwv$SUFFIX-fig*.png. Set ICADA to the icada binary (default: icada on PATH).
set -eu
dir=$1
out=$2
suffix=${3:-}
icada=${ICADA:-icada}
mkdir -p "$out"
plot() {
    name=$1
    title=$2
    shift 2
    "$icada" plot "$dir/brush.mcap" "$@" \
        --compare "$dir/pneumatic$suffix.mcap" --compare "$dir/airless$suffix.mcap" \
        --title "$title" -o "$out/hmmwv$suffix-$name.png" --quiet
}
plot fig59-chassis-velocity "Fig. 59: chassis longitudinal velocity (m/s)" "/bodies.bodies.chassis.velocity[0]"
plot fig60-chassis-x "Fig. 60: chassis longitudinal position (m)" "/bodies.bodies.chassis.position[0]"
plot fig61-chassis-z "Fig. 61: chassis reference vertical position (m)" "/bodies.bodies.chassis.position[2]"
plot fig62-spindle-z "Fig. 62: front-left spindle vertical position (m)" "/bodies.bodies.front-left/spindle.position[2]"
plot fig66-P-deformation "Fig. 66: vertical deformation at P (m)" "/ffr/chassis/P.deformation[2]"
plot fig67-P-deformation-3.33Hz "Fig. 67: vertical deformation at P, low-passed at 3.33 Hz (m)" "/ffr/chassis/P.deformation_filtered[2]"
plot fig68-P-axial-stress "Fig. 68: axial stress at P (Pa)" "/ffr/chassis/P.axial_stress.left-rail.56"
plot fig69-P-axial-stress-3.33Hz "Fig. 69: axial stress at P, low-passed at 3.33 Hz (Pa)" "/ffr/chassis/P.axial_stress_filtered.left-rail.56"
