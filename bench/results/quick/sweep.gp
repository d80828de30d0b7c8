$sweep0 << EOD
0.05,dp,3330,206460,27940,36.693,21.6558,3.5178
0.2,dp,1978,122636,20710,32.826,19.3264,5.3142
EOD
$sweep1 << EOD
0.05,dp-analytic,3330,206460,27940,33.496,21.6743,3.3924
0.2,dp-analytic,1978,122636,20710,26.017,19.3254,5.2835
EOD
$sweep2 << EOD
0.05,square,3330,206460,27940,43.080,15.0585,15.4127
0.2,square,1978,122636,20710,25.810,14.1680,16.4643
EOD
$sweep3 << EOD
0.05,rect,3330,206460,27940,32.075,16.4238,17.1219
0.2,rect,1978,122636,20710,24.546,16.4129,16.5883
EOD
$sweep4 << EOD
0.05,ellipse,3330,206460,27940,99.505,18.9629,8.3559
0.2,ellipse,1978,122636,20710,73.088,18.3601,8.7519
EOD
$dpq0 << EOD
0.2,1e-05,0.25,dp,1978,20710,28.932,19.3393,5.3255
0.2,0.0001,1,dp,1978,16609,48.003,19.3565,5.4825
0.2,0.001,4,dp,1978,13393,38.742,19.1609,6.3705
EOD
$dpq1 << EOD
0.2,1e-05,0.25,dp-analytic,1978,20710,25.019,19.3342,5.2981
0.2,0.0001,1,dp-analytic,1978,16609,57.293,19.3516,5.4551
0.2,0.001,4,dp-analytic,1978,13393,41.300,19.1658,6.3474
EOD
$dpq2 << EOD
0.2,1e-05,0.25,square,1978,20710,27.623,14.1775,16.4303
0.2,0.0001,1,square,1978,16609,48.002,14.1784,16.3293
0.2,0.001,4,square,1978,13393,35.553,14.5178,16.6003
EOD
$dpq3 << EOD
0.2,1e-05,0.25,rect,1978,20710,28.507,16.4035,16.5868
0.2,0.0001,1,rect,1978,16609,35.973,16.4016,16.5078
0.2,0.001,4,rect,1978,13393,36.191,16.2837,16.8515
EOD
$dpq4 << EOD
0.2,1e-05,0.25,ellipse,1978,20710,122.206,18.3516,8.7563
0.2,0.0001,1,ellipse,1978,16609,107.991,18.3849,8.6977
0.2,0.001,4,ellipse,1978,13393,112.124,18.3076,9.2657
EOD
set terminal pngcairo size 1100,450
set datafile separator ','
set grid
set key outside right
set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05
set output 'bench/results/quick/sweep_time.png'
set multiplot layout 1,2 title 'teapot grid 24, epsilon 0.05 0.2; llvmpipe (LLVM 15.0.6, 256 bits) / 4.5 (Core Profile) Mesa 22.3.6, 800x600'
set xlabel 'ms per frame (draw to glFinish)'; set ylabel 'PSNR vs reference (dB)'
plot $sweep0 using 6:7 with linespoints title 'dp', $sweep1 using 6:7 with linespoints title 'dp-analytic', $sweep2 using 6:7 with linespoints title 'square', $sweep3 using 6:7 with linespoints title 'rect', $sweep4 using 6:7 with linespoints title 'ellipse'
set xlabel 'ms per frame (draw to glFinish)'; set ylabel 'mean normal angle vs reference (deg)'
plot $sweep0 using 6:8 with linespoints title 'dp', $sweep1 using 6:8 with linespoints title 'dp-analytic', $sweep2 using 6:8 with linespoints title 'square', $sweep3 using 6:8 with linespoints title 'rect', $sweep4 using 6:8 with linespoints title 'ellipse'
unset multiplot
set output 'bench/results/quick/sweep_bytes.png'
set multiplot layout 1,2 title 'teapot grid 24, epsilon 0.05 0.2; llvmpipe (LLVM 15.0.6, 256 bits) / 4.5 (Core Profile) Mesa 22.3.6, 800x600'
set xlabel 'store kB (dpq)'; set ylabel 'PSNR vs reference (dB)'
plot $sweep0 using ($5/1000):7 with linespoints title 'dp', $sweep1 using ($5/1000):7 with linespoints title 'dp-analytic', $sweep2 using ($5/1000):7 with linespoints title 'square', $sweep3 using ($5/1000):7 with linespoints title 'rect', $sweep4 using ($5/1000):7 with linespoints title 'ellipse'
set xlabel 'store kB (dpq)'; set ylabel 'mean normal angle vs reference (deg)'
plot $sweep0 using ($5/1000):8 with linespoints title 'dp', $sweep1 using ($5/1000):8 with linespoints title 'dp-analytic', $sweep2 using ($5/1000):8 with linespoints title 'square', $sweep3 using ($5/1000):8 with linespoints title 'rect', $sweep4 using ($5/1000):8 with linespoints title 'ellipse'
unset multiplot
set output 'bench/results/quick/sweep_dpq.png'
set multiplot layout 1,2 title 'teapot grid 24, epsilon 0.2, dpq error bounds; llvmpipe (LLVM 15.0.6, 256 bits) / 4.5 (Core Profile) Mesa 22.3.6, 800x600'
set xlabel 'store kB (dpq, coarser bounds to the left)'; set ylabel 'PSNR vs reference (dB)'
plot $dpq0 using ($6/1000):8 with linespoints title 'dp', $dpq1 using ($6/1000):8 with linespoints title 'dp-analytic', $dpq2 using ($6/1000):8 with linespoints title 'square', $dpq3 using ($6/1000):8 with linespoints title 'rect', $dpq4 using ($6/1000):8 with linespoints title 'ellipse'
set xlabel 'store kB (dpq, coarser bounds to the left)'; set ylabel 'mean normal angle vs reference (deg)'
plot $dpq0 using ($6/1000):9 with linespoints title 'dp', $dpq1 using ($6/1000):9 with linespoints title 'dp-analytic', $dpq2 using ($6/1000):9 with linespoints title 'square', $dpq3 using ($6/1000):9 with linespoints title 'rect', $dpq4 using ($6/1000):9 with linespoints title 'ellipse'
unset multiplot
