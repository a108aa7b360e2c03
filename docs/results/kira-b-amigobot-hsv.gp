set terminal pngcairo size 900,420
set output 'docs/results/kira-b-amigobot-hsv.png'
set multiplot layout 1,2 title 'amigobot receives from pioneer, HSV / RGB (Fig. 8)'
set xlabel 'own instances per object'
set key bottom right font ',8'
set yrange [0:100]
set ylabel 'recall %'
plot for [i=0:5] 'docs/results/kira-b-amigobot-hsv.dat' using 1:(column(2+2*i)) with linespoints title word('own transfer transfer+learn raw-own raw-transfer raw-transfer+learn', i+1), 52.549 title 'property ceiling' dt 2
set ylabel 'precision %'
plot for [i=0:5] 'docs/results/kira-b-amigobot-hsv.dat' using 1:(column(3+2*i)) with linespoints title word('own transfer transfer+learn raw-own raw-transfer raw-transfer+learn', i+1)
unset multiplot
