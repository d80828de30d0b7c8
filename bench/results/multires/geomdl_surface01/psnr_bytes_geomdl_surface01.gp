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
37.066,29.3026
38.506,32.2500
44.224,35.9662
70.107,39.8132
EOD
$d1 << EOD
292.737,25.5784
595.366,25.9156
1044.554,26.2640
1472.928,27.4769
1763.486,28.0328
2186.253,28.4787
2344.277,28.4787
2792.654,28.4787
3095.188,28.4787
EOD
$d2 << EOD
37.066,29.3039
38.506,32.2554
44.224,35.9745
70.107,39.8474
EOD
$d3 << EOD
292.737,25.5778
595.366,25.9151
1023.740,27.0216
1472.928,27.4751
1763.486,28.0322
2186.253,28.4781
2634.630,28.4781
2792.654,28.4781
3095.188,28.4781
EOD
$d4 << EOD
37.969,33.6885
39.408,39.4176
45.126,46.4276
71.010,51.5109
100.177,51.5109
106.874,51.5109
123.503,51.5109
135.581,51.5109
165.244,51.5109
181.983,51.5109
210.145,55.5806
227.422,55.5806
240.754,55.5806
252.344,55.5806
264.702,55.5806
270.468,55.5806
276.141,55.5806
281.883,55.5806
299.636,55.5806
305.931,55.5806
311.417,55.5806
330.390,55.5806
335.894,55.5806
353.647,55.5806
371.812,55.5806
EOD
$d5 << EOD
292.737,38.8973
741.114,39.7586
899.139,42.6000
1327.513,44.1162
1630.046,44.2558
1932.675,44.6061
2223.233,44.6061
2672.421,46.3646
3095.188,62.1048
EOD
$d6 << EOD
36.980,29.7125
38.420,32.6495
EOD
$d7 << EOD
292.737,25.4838
595.366,25.7341
1044.554,26.2493
1467.320,26.7032
1915.697,26.7032
2344.071,26.7032
2502.096,26.7032
2804.629,26.7032
3095.188,26.7032
EOD
plot $d0 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 1 lc rgb '#1f77b4' title 'three-quarter 800x600, hierarchy', \
     $d1 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 2 lc rgb '#1f77b4' title 'three-quarter 800x600, single', \
     $d2 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 1 lc rgb '#d62728' title 'three-quarter 1920x1080, hierarchy', \
     $d3 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 2 lc rgb '#d62728' title 'three-quarter 1920x1080, single', \
     $d4 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 1 lc rgb '#2ca02c' title 'front@0.2 800x600, hierarchy', \
     $d5 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 2 lc rgb '#2ca02c' title 'front@0.2 800x600, single', \
     $d6 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 1 lc rgb '#9467bd' title 'far 60 px 800x600, hierarchy', \
     $d7 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 2 lc rgb '#9467bd' title 'far 60 px 800x600, single'
