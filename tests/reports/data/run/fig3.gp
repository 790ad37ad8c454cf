# Fig. 3: distributions of ω and v (scaled by each snapshot's σ), log scale, with the fitted generalized normal, the paper's exponents and the Gaussian (Maxwellian)
# Data: fig3_distributions.csv. Rebuild: gnuplot fig3.gp
set datafile separator ','
set datafile commentschars '#'
set terminal svg size 1200,520 dynamic enhanced font 'Helvetica,14' background '#ffffff'
set output 'fig3.svg'
set grid lc rgb '#dddddd'
set key top right box opaque
set style line 1 lc rgb '#1f77b4' pt 7 ps 0.8 lw 1.5
set style line 2 lc rgb '#d62728' pt 5 ps 0.8 lw 1.5
set style line 3 lc rgb '#2ca02c' pt 9 ps 0.9 lw 1.5
set style line 4 lc rgb '#555555' dt 2 lw 1.5
set offsets graph 0.04, graph 0.04, graph 0.06, graph 0.06
set offsets 0, 0, 0, 0
set logscale y
set format y '10^{%L}'
set yrange [1e-7:1]
set key bottom center box opaque samplen 2.5 spacing 1.1 font ',10'
set multiplot layout 1,2
set title '(a) spin ω_z'
set xlabel '(ω − ⟨ω⟩)/σ'
set ylabel 'probability density'
plot 'fig3_distributions.csv' skip 1 using 1:2:3:4 with yerrorbars ls 1 title 'simulation (68 % Poisson)', '' skip 1 using 1:5 with lines ls 2 dt 2 title 'fit, α = 1.6996(19)', '' skip 1 using 1:6 with lines ls 3 dt 4 title 'paper, α = 1.92(6)', '' skip 1 using 1:12 with lines ls 4 dt 1 lc rgb '#000000' title 'Gaussian (Maxwellian)'
set title '(b) velocity components'
set xlabel '(v − ⟨v⟩)/σ'
set ylabel 'probability density'
plot 'fig3_distributions.csv' skip 1 using 1:7:8:9 with yerrorbars ls 1 title 'simulation (68 % Poisson)', '' skip 1 using 1:10 with lines ls 2 dt 2 title 'fit, α = 1.5350(15)', '' skip 1 using 1:11 with lines ls 3 dt 4 title 'paper, α = 1.41(6)', '' skip 1 using 1:12 with lines ls 4 dt 1 lc rgb '#000000' title 'Gaussian (Maxwellian)'

unset multiplot
set output
set terminal pngcairo size 1200,520 enhanced font 'Helvetica,11' background '#ffffff'
set output 'fig3.png'
set grid lc rgb '#dddddd'
set key top right box opaque
set style line 1 lc rgb '#1f77b4' pt 7 ps 0.8 lw 1.5
set style line 2 lc rgb '#d62728' pt 5 ps 0.8 lw 1.5
set style line 3 lc rgb '#2ca02c' pt 9 ps 0.9 lw 1.5
set style line 4 lc rgb '#555555' dt 2 lw 1.5
set offsets graph 0.04, graph 0.04, graph 0.06, graph 0.06
set offsets 0, 0, 0, 0
set logscale y
set format y '10^{%L}'
set yrange [1e-7:1]
set key bottom center box opaque samplen 2.5 spacing 1.1 font ',10'
set multiplot layout 1,2
set title '(a) spin ω_z'
set xlabel '(ω − ⟨ω⟩)/σ'
set ylabel 'probability density'
plot 'fig3_distributions.csv' skip 1 using 1:2:3:4 with yerrorbars ls 1 title 'simulation (68 % Poisson)', '' skip 1 using 1:5 with lines ls 2 dt 2 title 'fit, α = 1.6996(19)', '' skip 1 using 1:6 with lines ls 3 dt 4 title 'paper, α = 1.92(6)', '' skip 1 using 1:12 with lines ls 4 dt 1 lc rgb '#000000' title 'Gaussian (Maxwellian)'
set title '(b) velocity components'
set xlabel '(v − ⟨v⟩)/σ'
set ylabel 'probability density'
plot 'fig3_distributions.csv' skip 1 using 1:7:8:9 with yerrorbars ls 1 title 'simulation (68 % Poisson)', '' skip 1 using 1:10 with lines ls 2 dt 2 title 'fit, α = 1.5350(15)', '' skip 1 using 1:11 with lines ls 3 dt 4 title 'paper, α = 1.41(6)', '' skip 1 using 1:12 with lines ls 4 dt 1 lc rgb '#000000' title 'Gaussian (Maxwellian)'

unset multiplot
set output
