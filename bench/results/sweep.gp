$sweep0 << EOD
0.02,dp,52499,3254938,121125,247.177,29.3359,1.3891
0.05,dp,13873,860126,76528,92.057,27.6245,1.4593
0.1,dp,12572,779464,70243,77.860,27.0980,1.6439
0.2,dp,11910,738420,68044,60.011,25.3600,1.8406
0.29,dp,11590,718580,67856,78.727,25.9127,1.7980
EOD
$sweep1 << EOD
0.02,dp-analytic,52499,3254938,121125,212.257,29.6361,1.1032
0.05,dp-analytic,13873,860126,76528,71.004,27.6626,1.3080
0.1,dp-analytic,12572,779464,70243,64.704,26.9956,1.5700
0.2,dp-analytic,11910,738420,68044,50.722,25.3689,1.8276
0.29,dp-analytic,11590,718580,67856,61.454,25.9217,1.8059
EOD
$sweep2 << EOD
0.02,square,52499,3254938,121125,149.336,17.9400,7.2943
0.05,square,13873,860126,76528,75.361,16.8785,9.0087
0.1,square,12572,779464,70243,71.944,16.6774,8.9648
0.2,square,11910,738420,68044,84.039,16.9000,8.8058
0.29,square,11590,718580,67856,61.528,16.5505,8.9325
EOD
$sweep3 << EOD
0.02,rect,52499,3254938,121125,127.103,19.4212,7.3071
0.05,rect,13873,860126,76528,74.041,19.4517,8.1281
0.1,rect,12572,779464,70243,56.385,19.5251,7.7747
0.2,rect,11910,738420,68044,57.889,19.7327,7.5158
0.29,rect,11590,718580,67856,55.508,20.2854,7.3278
EOD
$sweep4 << EOD
0.02,ellipse,52499,3254938,121125,317.334,21.5719,3.3247
0.05,ellipse,13873,860126,76528,188.131,21.8742,3.3044
0.1,ellipse,12572,779464,70243,162.505,21.8781,3.2791
0.2,ellipse,11910,738420,68044,175.831,22.2330,3.2832
0.29,ellipse,11590,718580,67856,144.035,22.6783,3.2057
EOD
$dpq0 << EOD
0.1,1e-05,0.25,dp,12572,70243,72.852,27.0898,1.7085
0.1,0.0001,1,dp,12572,52733,80.129,26.9700,1.9494
0.1,0.001,4,dp,12572,39908,80.243,25.6812,3.2370
EOD
$dpq1 << EOD
0.1,1e-05,0.25,dp-analytic,12572,70243,51.853,26.9785,1.6355
0.1,0.0001,1,dp-analytic,12572,52733,60.147,26.8758,1.8808
0.1,0.001,4,dp-analytic,12572,39908,73.625,25.6394,3.1904
EOD
$dpq2 << EOD
0.1,1e-05,0.25,square,12572,70243,44.326,16.6724,8.9703
0.1,0.0001,1,square,12572,52733,76.628,16.6292,9.0275
0.1,0.001,4,square,12572,39908,71.977,16.7411,9.3769
EOD
$dpq3 << EOD
0.1,1e-05,0.25,rect,12572,70243,64.288,19.5269,7.7767
0.1,0.0001,1,rect,12572,52733,59.937,19.5089,7.8617
0.1,0.001,4,rect,12572,39908,68.316,19.4028,8.2340
EOD
$dpq4 << EOD
0.1,1e-05,0.25,ellipse,12572,70243,175.784,21.8693,3.2848
0.1,0.0001,1,ellipse,12572,52733,152.312,21.8482,3.3755
0.1,0.001,4,ellipse,12572,39908,186.630,21.4286,4.2905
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
