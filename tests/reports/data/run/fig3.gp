# Fig. 3: distributions of ω and v (scaled by each snapshot's σ), log scale, with the fitted generalized normal, the paper's exponents and the Gaussian (Maxwellian)
# Data: fig3_distributions.csv. Rebuild: gnuplot fig3.gp
set datafile separator ','
set datafile commentschars '#'
set terminal svg size 1200,760 dynamic enhanced font 'Helvetica,14' background '#ffffff'
set output 'fig3.svg'
set grid lc rgb '#dddddd'
set key top right box opaque
set style line 1 lc rgb '#1f77b4' pt 7 ps 0.8 lw 1.5
set style line 2 lc rgb '#d62728' pt 5 ps 0.8 lw 1.5
set style line 3 lc rgb '#2ca02c' pt 9 ps 0.9 lw 1.5
set style line 4 lc rgb '#555555' dt 2 lw 1.5
set offsets graph 0.04, graph 0.04, graph 0.06, graph 0.06
set offsets 0, 0, 0, 0
set xrange [-8:8]
set lmargin 10
set rmargin 2
set multiplot
unset arrow
set arrow from -8, graph 0 to -8, graph 1 nohead dt 3 lw 1.5 lc rgb '#d62728' back
set arrow from 8, graph 0 to 8, graph 1 nohead dt 3 lw 1.5 lc rgb '#d62728' back
set origin 0, 0.3
set size 0.5, 0.7
set bmargin 0.5
set tmargin 2.5
set format x ''
unset xlabel
set logscale y
set format y '10^{%L}'
set yrange [1e-7:1]
set key bottom center box opaque samplen 2.5 spacing 1.1 font ',10'
set title '(a) spin ω_z, fitted over |x| ≤ 8σ'
set ylabel 'probability density'
plot 'fig3_distributions.csv' skip 1 using 1:2:3:4 with yerrorbars ls 1 title 'simulation (68 % Poisson)', '' skip 1 using 1:5 with lines ls 2 dt 2 title 'fit, α = 1.6996(19)', '' skip 1 using 1:6 with lines ls 3 dt 4 title 'paper, α = 1.92(6)', '' skip 1 using 1:12 with lines ls 4 dt 1 lc rgb '#000000' title 'Gaussian (Maxwellian)'
set origin 0, 0
set size 0.5, 0.3
set tmargin 0.5
set bmargin 3.5
set format x '%g'
unset logscale y
set format y '%g'
set yrange [0.79303815420266099:3]
unset key
unset title
set xlabel '(ω − ⟨ω⟩)/σ'
set ylabel 'data / fit'
plot 1 with lines ls 4 lc rgb '#000000', 'fig3_distributions.csv' skip 1 using 1:13:14:15 with yerrorbars ls 1 ps 0.5
unset arrow
set arrow from -8, graph 0 to -8, graph 1 nohead dt 3 lw 1.5 lc rgb '#d62728' back
set arrow from 8, graph 0 to 8, graph 1 nohead dt 3 lw 1.5 lc rgb '#d62728' back
set origin 0.5, 0.3
set size 0.5, 0.7
set bmargin 0.5
set tmargin 2.5
set format x ''
unset xlabel
set logscale y
set format y '10^{%L}'
set yrange [1e-7:1]
set key bottom center box opaque samplen 2.5 spacing 1.1 font ',10'
set title '(b) velocity components, fitted over |x| ≤ 8σ'
set ylabel 'probability density'
plot 'fig3_distributions.csv' skip 1 using 1:7:8:9 with yerrorbars ls 1 title 'simulation (68 % Poisson)', '' skip 1 using 1:10 with lines ls 2 dt 2 title 'fit, α = 1.5350(15)', '' skip 1 using 1:11 with lines ls 3 dt 4 title 'paper, α = 1.41(6)', '' skip 1 using 1:12 with lines ls 4 dt 1 lc rgb '#000000' title 'Gaussian (Maxwellian)'
set origin 0.5, 0
set size 0.5, 0.3
set tmargin 0.5
set bmargin 3.5
set format x '%g'
unset logscale y
set format y '%g'
set yrange [0.72852679908898677:3]
unset key
unset title
set xlabel '(v − ⟨v⟩)/σ'
set ylabel 'data / fit'
plot 1 with lines ls 4 lc rgb '#000000', 'fig3_distributions.csv' skip 1 using 1:17:18:19 with yerrorbars ls 1 ps 0.5
unset multiplot

unset multiplot
set output
set terminal pngcairo size 1200,760 enhanced font 'Helvetica,11' background '#ffffff'
set output 'fig3.png'
set grid lc rgb '#dddddd'
set key top right box opaque
set style line 1 lc rgb '#1f77b4' pt 7 ps 0.8 lw 1.5
set style line 2 lc rgb '#d62728' pt 5 ps 0.8 lw 1.5
set style line 3 lc rgb '#2ca02c' pt 9 ps 0.9 lw 1.5
set style line 4 lc rgb '#555555' dt 2 lw 1.5
set offsets graph 0.04, graph 0.04, graph 0.06, graph 0.06
set offsets 0, 0, 0, 0
set xrange [-8:8]
set lmargin 10
set rmargin 2
set multiplot
unset arrow
set arrow from -8, graph 0 to -8, graph 1 nohead dt 3 lw 1.5 lc rgb '#d62728' back
set arrow from 8, graph 0 to 8, graph 1 nohead dt 3 lw 1.5 lc rgb '#d62728' back
set origin 0, 0.3
set size 0.5, 0.7
set bmargin 0.5
set tmargin 2.5
set format x ''
unset xlabel
set logscale y
set format y '10^{%L}'
set yrange [1e-7:1]
set key bottom center box opaque samplen 2.5 spacing 1.1 font ',10'
set title '(a) spin ω_z, fitted over |x| ≤ 8σ'
set ylabel 'probability density'
plot 'fig3_distributions.csv' skip 1 using 1:2:3:4 with yerrorbars ls 1 title 'simulation (68 % Poisson)', '' skip 1 using 1:5 with lines ls 2 dt 2 title 'fit, α = 1.6996(19)', '' skip 1 using 1:6 with lines ls 3 dt 4 title 'paper, α = 1.92(6)', '' skip 1 using 1:12 with lines ls 4 dt 1 lc rgb '#000000' title 'Gaussian (Maxwellian)'
set origin 0, 0
set size 0.5, 0.3
set tmargin 0.5
set bmargin 3.5
set format x '%g'
unset logscale y
set format y '%g'
set yrange [0.79303815420266099:3]
unset key
unset title
set xlabel '(ω − ⟨ω⟩)/σ'
set ylabel 'data / fit'
plot 1 with lines ls 4 lc rgb '#000000', 'fig3_distributions.csv' skip 1 using 1:13:14:15 with yerrorbars ls 1 ps 0.5
unset arrow
set arrow from -8, graph 0 to -8, graph 1 nohead dt 3 lw 1.5 lc rgb '#d62728' back
set arrow from 8, graph 0 to 8, graph 1 nohead dt 3 lw 1.5 lc rgb '#d62728' back
set origin 0.5, 0.3
set size 0.5, 0.7
set bmargin 0.5
set tmargin 2.5
set format x ''
unset xlabel
set logscale y
set format y '10^{%L}'
set yrange [1e-7:1]
set key bottom center box opaque samplen 2.5 spacing 1.1 font ',10'
set title '(b) velocity components, fitted over |x| ≤ 8σ'
set ylabel 'probability density'
plot 'fig3_distributions.csv' skip 1 using 1:7:8:9 with yerrorbars ls 1 title 'simulation (68 % Poisson)', '' skip 1 using 1:10 with lines ls 2 dt 2 title 'fit, α = 1.5350(15)', '' skip 1 using 1:11 with lines ls 3 dt 4 title 'paper, α = 1.41(6)', '' skip 1 using 1:12 with lines ls 4 dt 1 lc rgb '#000000' title 'Gaussian (Maxwellian)'
set origin 0.5, 0
set size 0.5, 0.3
set tmargin 0.5
set bmargin 3.5
set format x '%g'
unset logscale y
set format y '%g'
set yrange [0.72852679908898677:3]
unset key
unset title
set xlabel '(v − ⟨v⟩)/σ'
set ylabel 'data / fit'
plot 1 with lines ls 4 lc rgb '#000000', 'fig3_distributions.csv' skip 1 using 1:17:18:19 with yerrorbars ls 1 ps 0.5
unset multiplot

unset multiplot
set output
