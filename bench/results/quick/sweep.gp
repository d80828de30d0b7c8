$sweep0 << EOD
0.05,dp,3330,206460,26267,20.581,22.9392,2.5114
0.2,dp,1978,122636,19432,16.027,19.8771,4.6171
EOD
$sweep1 << EOD
0.05,dp-analytic,3330,206460,26267,22.005,23.0235,2.3514
0.2,dp-analytic,1978,122636,19432,11.160,19.8977,4.5038
EOD
$sweep2 << EOD
0.05,square,3330,206460,26267,13.380,15.0585,15.4127
0.2,square,1978,122636,19432,13.306,14.1680,16.4643
EOD
$sweep3 << EOD
0.05,rect,3330,206460,26267,13.023,16.4238,17.1219
0.2,rect,1978,122636,19432,10.686,16.4129,16.5883
EOD
$sweep4 << EOD
0.05,ellipse,3330,206460,26267,40.650,18.9629,8.3559
0.2,ellipse,1978,122636,19432,27.058,18.3601,8.7519
EOD
$dpq0 << EOD
0.2,1e-05,0.25,dp,1978,19432,15.224,19.8925,4.6536
0.2,0.0001,1,dp,1978,15842,15.562,19.8794,4.8709
0.2,0.001,4,dp,1978,13014,19.262,19.5055,5.9612
EOD
$dpq1 << EOD
0.2,1e-05,0.25,dp-analytic,1978,19432,12.639,19.9108,4.5421
0.2,0.0001,1,dp-analytic,1978,15842,12.553,19.8994,4.7678
0.2,0.001,4,dp-analytic,1978,13014,14.149,19.5085,5.8812
EOD
$dpq2 << EOD
0.2,1e-05,0.25,square,1978,19432,10.340,14.1775,16.4303
0.2,0.0001,1,square,1978,15842,14.205,14.1784,16.3293
0.2,0.001,4,square,1978,13014,15.428,14.5137,16.6373
EOD
$dpq3 << EOD
0.2,1e-05,0.25,rect,1978,19432,14.775,16.4035,16.5868
0.2,0.0001,1,rect,1978,15842,8.229,16.4016,16.5078
0.2,0.001,4,rect,1978,13014,12.423,16.2478,16.8983
EOD
$dpq4 << EOD
0.2,1e-05,0.25,ellipse,1978,19432,29.450,18.3516,8.7563
0.2,0.0001,1,ellipse,1978,15842,38.181,18.3849,8.6977
0.2,0.001,4,ellipse,1978,13014,29.672,18.2974,9.2696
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
