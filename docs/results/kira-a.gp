set terminal pngcairo size 600,400
set output 'docs/results/kira-a.png'
set xlabel 'shared instances'
set ylabel 'properties'
set logscale x
set yrange [0:11]
set key bottom right
plot 'docs/results/kira-a.dat' using 1:2:3 with yerrorlines title 'correct pairs (mean ± sd)', '' using 1:4 with linespoints title 'pairs mapped', 8 title 'paper: 8 of 10' dt 2
