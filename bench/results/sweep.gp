$sweep0 << EOD
0.02,dp,52499,3254938,114050,117.766,31.6158,0.9138
0.05,dp,13873,860126,73892,32.099,30.2218,0.9922
0.1,dp,12572,779464,67483,32.477,29.4553,1.2524
0.2,dp,11910,738420,65538,30.370,26.5471,1.5833
0.29,dp,11590,718580,65469,24.587,26.4604,1.6547
EOD
$sweep1 << EOD
0.02,dp-analytic,52499,3254938,114050,90.000,31.6914,0.7747
0.05,dp-analytic,13873,860126,73892,28.216,30.3438,0.8675
0.1,dp-analytic,12572,779464,67483,19.586,29.7588,1.1398
0.2,dp-analytic,11910,738420,65538,24.895,26.9875,1.4660
0.29,dp-analytic,11590,718580,65469,27.295,26.6618,1.5716
EOD
$sweep2 << EOD
0.02,square,52499,3254938,114050,59.620,17.9400,7.2943
0.05,square,13873,860126,73892,20.006,16.8785,9.0087
0.1,square,12572,779464,67483,19.329,16.6774,8.9648
0.2,square,11910,738420,65538,19.197,16.9000,8.8058
0.29,square,11590,718580,65469,20.139,16.5505,8.9325
EOD
$sweep3 << EOD
0.02,rect,52499,3254938,114050,56.886,19.4212,7.3071
0.05,rect,13873,860126,73892,17.018,19.4517,8.1281
0.1,rect,12572,779464,67483,20.878,19.5251,7.7747
0.2,rect,11910,738420,65538,19.545,19.7327,7.5158
0.29,rect,11590,718580,65469,18.588,20.2854,7.3278
EOD
$sweep4 << EOD
0.02,ellipse,52499,3254938,114050,130.910,21.5719,3.3247
0.05,ellipse,13873,860126,73892,42.360,21.8742,3.3044
0.1,ellipse,12572,779464,67483,44.776,21.8781,3.2791
0.2,ellipse,11910,738420,65538,47.043,22.2330,3.2832
0.29,ellipse,11590,718580,65469,35.990,22.6783,3.2057
EOD
$dpq0 << EOD
0.1,1e-05,0.25,dp,12572,67483,31.444,29.3465,1.3346
0.1,0.0001,1,dp,12572,51067,27.345,29.1377,1.6118
0.1,0.001,4,dp,12572,39005,27.436,26.5454,3.1186
EOD
$dpq1 << EOD
0.1,1e-05,0.25,dp-analytic,12572,67483,20.200,29.6281,1.2227
0.1,0.0001,1,dp-analytic,12572,51067,21.806,29.3780,1.5098
0.1,0.001,4,dp-analytic,12572,39005,25.599,26.6930,3.0449
EOD
$dpq2 << EOD
0.1,1e-05,0.25,square,12572,67483,15.533,16.6724,8.9703
0.1,0.0001,1,square,12572,51067,19.135,16.6292,9.0275
0.1,0.001,4,square,12572,39005,19.368,16.7411,9.3769
EOD
$dpq3 << EOD
0.1,1e-05,0.25,rect,12572,67483,16.470,19.5269,7.7767
0.1,0.0001,1,rect,12572,51067,18.671,19.5089,7.8617
0.1,0.001,4,rect,12572,39005,16.334,19.4028,8.2340
EOD
$dpq4 << EOD
0.1,1e-05,0.25,ellipse,12572,67483,39.654,21.8693,3.2848
0.1,0.0001,1,ellipse,12572,51067,48.543,21.8482,3.3755
0.1,0.001,4,ellipse,12572,39005,47.858,21.4286,4.2905
EOD
set terminal pngcairo size 1100,450
set datafile separator ','
set grid
set key outside right
set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05
set output 'bench/results/sweep_time.png'
set multiplot layout 1,2 title 'teapot grid 70, epsilon 0.02 0.05 0.1 0.2 0.29; llvmpipe (LLVM 15.0.6, 256 bits) / 4.5 (Core Profile) Mesa 22.3.6, 800x600'
set xlabel 'ms per frame (draw to glFinish)'; set ylabel 'PSNR vs reference (dB)'
plot $sweep0 using 6:7 with linespoints title 'dp', $sweep1 using 6:7 with linespoints title 'dp-analytic', $sweep2 using 6:7 with linespoints title 'square', $sweep3 using 6:7 with linespoints title 'rect', $sweep4 using 6:7 with linespoints title 'ellipse'
set xlabel 'ms per frame (draw to glFinish)'; set ylabel 'mean normal angle vs reference (deg)'
plot $sweep0 using 6:8 with linespoints title 'dp', $sweep1 using 6:8 with linespoints title 'dp-analytic', $sweep2 using 6:8 with linespoints title 'square', $sweep3 using 6:8 with linespoints title 'rect', $sweep4 using 6:8 with linespoints title 'ellipse'
unset multiplot
set output 'bench/results/sweep_bytes.png'
set multiplot layout 1,2 title 'teapot grid 70, epsilon 0.02 0.05 0.1 0.2 0.29; llvmpipe (LLVM 15.0.6, 256 bits) / 4.5 (Core Profile) Mesa 22.3.6, 800x600'
set xlabel 'store kB (dpq)'; set ylabel 'PSNR vs reference (dB)'
plot $sweep0 using ($5/1000):7 with linespoints title 'dp', $sweep1 using ($5/1000):7 with linespoints title 'dp-analytic', $sweep2 using ($5/1000):7 with linespoints title 'square', $sweep3 using ($5/1000):7 with linespoints title 'rect', $sweep4 using ($5/1000):7 with linespoints title 'ellipse'
set xlabel 'store kB (dpq)'; set ylabel 'mean normal angle vs reference (deg)'
plot $sweep0 using ($5/1000):8 with linespoints title 'dp', $sweep1 using ($5/1000):8 with linespoints title 'dp-analytic', $sweep2 using ($5/1000):8 with linespoints title 'square', $sweep3 using ($5/1000):8 with linespoints title 'rect', $sweep4 using ($5/1000):8 with linespoints title 'ellipse'
unset multiplot
set output 'bench/results/sweep_dpq.png'
set multiplot layout 1,2 title 'teapot grid 70, epsilon 0.1, dpq error bounds; llvmpipe (LLVM 15.0.6, 256 bits) / 4.5 (Core Profile) Mesa 22.3.6, 800x600'
set xlabel 'store kB (dpq, coarser bounds to the left)'; set ylabel 'PSNR vs reference (dB)'
plot $dpq0 using ($6/1000):8 with linespoints title 'dp', $dpq1 using ($6/1000):8 with linespoints title 'dp-analytic', $dpq2 using ($6/1000):8 with linespoints title 'square', $dpq3 using ($6/1000):8 with linespoints title 'rect', $dpq4 using ($6/1000):8 with linespoints title 'ellipse'
set xlabel 'store kB (dpq, coarser bounds to the left)'; set ylabel 'mean normal angle vs reference (deg)'
plot $dpq0 using ($6/1000):9 with linespoints title 'dp', $dpq1 using ($6/1000):9 with linespoints title 'dp-analytic', $dpq2 using ($6/1000):9 with linespoints title 'square', $dpq3 using ($6/1000):9 with linespoints title 'rect', $dpq4 using ($6/1000):9 with linespoints title 'ellipse'
unset multiplot
