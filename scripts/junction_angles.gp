# The junctions' in-plane rotation along a pull: the largest and the rms over the FE
# grid's junction connectors (coupled_pullout's junction_rotation_* columns), for up to
# three runs.
# usage: gnuplot -e "out='angles.png'; a='RUN/pullout.csv'; la='label'; b='...'; lb='...'" scripts/junction_angles.gp
set datafile separator ','
set terminal pngcairo size 900,600 font ',11'
set output out
set xlabel 'pull-out displacement [mm]'
set ylabel 'junction in-plane rotation [degree]'
set key top left
set grid
set logscale y
set yrange [0.05:*]
set autoscale xfix
plot a using 'displacement_mm':'junction_rotation_max_deg' with lines lw 2 lc rgb '#1f77b4' title la.' largest', \
     a using 'displacement_mm':'junction_rotation_rms_deg' with lines lw 2 dt 2 lc rgb '#1f77b4' title la.' rms', \
     b using 'displacement_mm':'junction_rotation_max_deg' with lines lw 2 lc rgb '#d62728' title lb.' largest', \
     b using 'displacement_mm':'junction_rotation_rms_deg' with lines lw 2 dt 2 lc rgb '#d62728' title lb.' rms', \
     0.3 with lines lc rgb '#555555' dt 3 title 'yield range 0.3-3 degree', 3.0 with lines lc rgb '#555555' dt 3 notitle
