set terminal pngcairo size 1100,500 noenhanced
set datafile separator ','
set grid
set key outside right
set output 'psnr_bytes_geomdl_surface01.png'
set logscale x
set xlabel 'KiB received'
set ylabel 'PSNR vs reference, dB'
set title 'geomdl_surface01: PSNR against bytes received (solid: hierarchy, dashed: single level)'
$d0 << EOD
17.421,29.3026
18.860,32.2500
24.578,35.9662
50.462,39.8132
EOD
$d1 << EOD
292.335,25.5784
616.507,25.9156
1044.881,27.0223
1494.068,27.4769
1784.627,28.0328
2207.394,28.4787
2365.418,28.4787
2813.795,28.4787
3116.328,28.4787
EOD
$d2 << EOD
17.421,29.3039
18.860,32.2554
24.578,35.9745
50.462,39.8474
EOD
$d3 << EOD
292.335,25.5778
616.507,25.9151
1044.881,27.0216
1494.068,27.4752
1784.627,28.0323
2207.394,28.4781
2365.418,28.4781
2813.795,28.4781
3116.328,28.4781
EOD
$d4 << EOD
18.323,33.6885
19.763,39.4176
25.480,46.4276
51.364,51.5109
80.531,51.5109
97.160,51.5109
103.857,51.5109
133.521,51.5109
145.599,51.5109
173.760,55.5806
190.499,55.5806
207.776,55.5806
221.108,55.5806
232.698,55.5806
238.464,55.5806
244.206,55.5806
256.564,55.5806
262.237,55.5806
279.990,55.5806
298.963,55.5806
305.258,55.5806
310.744,55.5806
316.248,55.5806
334.412,55.5806
352.166,55.5806
EOD
$d5 << EOD
292.335,38.8973
740.712,39.7586
898.736,42.6000
1327.110,44.1162
1629.644,44.2558
1953.815,44.6038
2244.374,44.6038
2693.562,46.3611
3116.328,61.9729
EOD
$d6 << EOD
17.335,29.7125
18.774,32.6495
EOD
$d7 << EOD
292.335,25.4838
616.507,25.7341
1065.694,26.2493
1488.461,26.7032
1936.838,26.7032
2094.862,26.7032
2523.236,26.7032
2825.770,26.7032
3116.328,26.7032
EOD
plot $d0 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 1 lc rgb '#1f77b4' title 'three-quarter 800x600, hierarchy', \
     $d1 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 2 lc rgb '#1f77b4' title 'three-quarter 800x600, single', \
     $d2 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 1 lc rgb '#d62728' title 'three-quarter 1920x1080, hierarchy', \
     $d3 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 2 lc rgb '#d62728' title 'three-quarter 1920x1080, single', \
     $d4 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 1 lc rgb '#2ca02c' title 'front@0.2 800x600, hierarchy', \
     $d5 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 2 lc rgb '#2ca02c' title 'front@0.2 800x600, single', \
     $d6 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 1 lc rgb '#9467bd' title 'far 60 px 800x600, hierarchy', \
     $d7 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 2 lc rgb '#9467bd' title 'far 60 px 800x600, single'
