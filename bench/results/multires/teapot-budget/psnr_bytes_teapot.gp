set terminal pngcairo size 1100,500 noenhanced
set datafile separator ','
set grid
set key outside right
set output 'psnr_bytes_teapot.png'
set logscale x
set xlabel 'KiB received'
set ylabel 'PSNR vs reference, dB'
set title 'teapot: PSNR against bytes received (solid: hierarchy, dashed: single level)'
$d0 << EOD
220.754,27.6347
EOD
$d1 << EOD
56.662,6.9681
160.407,7.7593
401.607,10.9867
551.214,11.0536
687.309,11.2883
704.533,11.3572
721.835,11.4304
963.035,11.6384
1097.701,11.6682
1149.632,11.8091
1253.377,12.8659
1494.577,14.3509
1644.184,14.3559
1669.334,14.8558
1769.206,14.8686
1821.137,15.0257
1846.264,15.1770
1871.385,15.3606
1975.130,17.2626
2000.254,17.3519
2149.860,17.3519
2253.605,18.1439
2353.478,18.1443
2405.408,18.7445
2646.608,18.7501
2746.480,18.7501
2807.897,19.8605
2866.887,20.1166
2966.759,20.1166
3025.125,27.3363
3083.709,42.6329
3233.315,42.6329
EOD
plot $d0 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 1 lc rgb '#1f77b4' title 'three-quarter 800x600, hierarchy', \
     $d1 using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt 2 lc rgb '#1f77b4' title 'three-quarter 800x600, single'
