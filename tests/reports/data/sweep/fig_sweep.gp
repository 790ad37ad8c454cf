# R and temperatures against r (points: simulation, ±1 standard error; dashed: mean field, computed densely from the theory; α_ω and α_v with statistical and fit-range errors in quadrature)
# Data: fig_sweep.csv. Rebuild: gnuplot fig_sweep.gp
set datafile separator ','
set datafile commentschars '#'
set terminal svg size 1500,520 dynamic enhanced font 'Helvetica,14' background '#ffffff'
set output 'fig_sweep.svg'
set grid lc rgb '#dddddd'
set key top right box opaque
set style line 1 lc rgb '#1f77b4' pt 7 ps 0.8 lw 1.5
set style line 2 lc rgb '#d62728' pt 5 ps 0.8 lw 1.5
set style line 3 lc rgb '#2ca02c' pt 9 ps 0.9 lw 1.5
set style line 4 lc rgb '#555555' dt 2 lw 1.5
set offsets graph 0.04, graph 0.04, graph 0.06, graph 0.06
set key inside top left Left reverse samplen 2 font ',9' noopaque nobox
set offsets graph 0.04, graph 0.04, graph 0.3, graph 0.06
set xlabel 'r'
set multiplot layout 1,3
set title '(a) temperatures'
set ylabel 'T / T_0'
plot 'fig_sweep.csv' skip 2 using 1:5:6 with yerrorbars ls 1 title 'T_{rot}', '' skip 2 using 1:10 with lines ls 1 dt 2 title 'T_{rot} mean field', '' skip 2 using 1:3:4 with yerrorbars ls 2 title 'T_{tr}', '' skip 2 using 1:9 with lines ls 2 dt 2 title 'T_{tr} mean field'
set title '(b) R = T_{rot}/T_{tr}'
set ylabel 'R'
plot 'fig_sweep.csv' skip 2 using 1:7:8 with yerrorbars ls 1 title 'simulation', '' skip 2 using 1:11 with lines ls 4 title 'mean field'
set title '(c) exponents α'
set ylabel 'α'
plot 'fig_sweep.csv' skip 2 using 1:12:(sqrt($13**2 + ($14 == $14 ? $14**2 : 0))) with yerrorbars ls 1 title 'α_{ω}', '' skip 2 using 1:15:(sqrt($16**2 + ($17 == $17 ? $17**2 : 0))) with yerrorbars ls 2 title 'α_{v}'

unset multiplot
set output
set terminal pngcairo size 1500,520 enhanced font 'Helvetica,11' background '#ffffff'
set output 'fig_sweep.png'
set grid lc rgb '#dddddd'
set key top right box opaque
set style line 1 lc rgb '#1f77b4' pt 7 ps 0.8 lw 1.5
set style line 2 lc rgb '#d62728' pt 5 ps 0.8 lw 1.5
set style line 3 lc rgb '#2ca02c' pt 9 ps 0.9 lw 1.5
set style line 4 lc rgb '#555555' dt 2 lw 1.5
set offsets graph 0.04, graph 0.04, graph 0.06, graph 0.06
set key inside top left Left reverse samplen 2 font ',9' noopaque nobox
set offsets graph 0.04, graph 0.04, graph 0.3, graph 0.06
set xlabel 'r'
set multiplot layout 1,3
set title '(a) temperatures'
set ylabel 'T / T_0'
plot 'fig_sweep.csv' skip 2 using 1:5:6 with yerrorbars ls 1 title 'T_{rot}', '' skip 2 using 1:10 with lines ls 1 dt 2 title 'T_{rot} mean field', '' skip 2 using 1:3:4 with yerrorbars ls 2 title 'T_{tr}', '' skip 2 using 1:9 with lines ls 2 dt 2 title 'T_{tr} mean field'
set title '(b) R = T_{rot}/T_{tr}'
set ylabel 'R'
plot 'fig_sweep.csv' skip 2 using 1:7:8 with yerrorbars ls 1 title 'simulation', '' skip 2 using 1:11 with lines ls 4 title 'mean field'
set title '(c) exponents α'
set ylabel 'α'
plot 'fig_sweep.csv' skip 2 using 1:12:(sqrt($13**2 + ($14 == $14 ? $14**2 : 0))) with yerrorbars ls 1 title 'α_{ω}', '' skip 2 using 1:15:(sqrt($16**2 + ($17 == $17 ? $17**2 : 0))) with yerrorbars ls 2 title 'α_{v}'

unset multiplot
set output
