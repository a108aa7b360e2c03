set terminal pngcairo size 720,420
set output 'docs/results/chained-colours.png'
set title 'Chained learning over DDS: colours (test accuracy per hop)'
set xlabel 'hops from the robot taught by people'
set ylabel 'accuracy'
set yrange [0:1]
set xtics 0,1,3
set key bottom left
set grid
$thesis << EOD
0 0.8827
2 0.7905
EOD
plot 'docs/results/chained-colours.dat' using 1:2 with linespoints lw 2 title 'same camera', 'docs/results/chained-colours.dat' using 1:3 with linespoints lw 2 title 'good -> degraded', 'docs/results/chained-colours.dat' using 1:4 with linespoints lw 2 title 'degraded -> good', $thesis using 1:2 with points pt 7 ps 1.5 title 'Potnis 2018 (colours, 88.27 -> 79.05 %)', 0.166667 dt 2 title 'chance'
