# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers controller, options, sample rate, gains, nominal model and valve.
schema_version: 1
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 34.05046667620514
    unit: 1/s
  beta:
    value: 117.89854926818772
    unit: N/s^2
  c1:
    value: 332.76738236764714
    unit: 1/s
  c2:
    value: 151.4278791289187
    unit: 1/s
  k1_bar:
    value: 468.7605023492822
    unit: 1/s^2
  k2_bar:
    value: 256.1953108666496
    unit: 1/s
  eps1:
    value: 3.4125205897851316e-18
    unit: adaptation gain
  eps2:
    value: 1.4623950479274452e-24
    unit: adaptation gain
  eps3:
    value: 0.16247554793796107
    unit: adaptation gain
  phi:
    value: 34715.93001278004
    unit: N/s^2
nominal_model:
  bulk_modulus:
    value: 1000000000.0
    unit: Pa
  total_volume:
    value: 0.00038
    unit: m^3
  piston_area:
    value: 0.00188
    unit: m^2
  moving_mass:
    value: 530.0
    unit: kg
  viscous_damping:
    value: 7000.0
    unit: N*s/m
  sensor_stiffness:
    value: 19000000.0
    unit: N/m
  leakage:
    value: 6.9e-13
    unit: m^3/(s*Pa)
  disturbance_bandwidth:
    value: 100.0
    unit: rad/s
  theta1:
    value: 3.5471698113207544e-06
    unit: m^2/kg
  theta2:
    value: 13.20754716981132
    unit: 1/s
  theta3:
    value: 0.0018867924528301887
    unit: 1/kg
  theta4:
    value: 19789473684.210526
    unit: N/(m^3)
  theta5:
    value: 7.263157894736842
    unit: 1/s
  theta6:
    value: 10526315789473.684
    unit: Pa/m^3
valve:
  u_max:
    value: 10.0
    unit: V
  rated_flow:
    value: 0.0006333333333333333
    unit: m^3/s
  rated_pressure_drop:
    value: 7000000.0
    unit: Pa
  supply_pressure:
    value: 9000000.0
    unit: Pa
provenance:
  toolkit_version: 0.1.0
  source_revision: 408b414d5c8a869ad43169dbb018cfd1607a5c61+dirty
  created_utc: '2026-12-13T01:28:42Z'
  study: rasmc_robust
  study_hash: d63d1bb6564523f4
  trial: 371
  origin: optuna
  optimizer: cmaes
  seed: 3
  objectives:
    rmse_cvar0.9: 377.64415477486915
  per_scenario:
    rmse_N@multisine/step/rig#0: 100.30562372759445
    rmse_N@multisine/step/rig#1: 143.9317775039329
    rmse_N@multisine/step/rig#2: 292.5553366896871
    rmse_N@multisine/step/rig#3: 109.66926880460754
    rmse_N@multisine/step/rig#4: 92.74439619406705
    rmse_N@multisine/step/rig#5: 104.8118983228505
    rmse_N@multisine/step/rig#6: 107.36529064911385
    rmse_N@multisine/step/rig#7: 172.19534280795148
    rmse_N@multisine/step/rig#8: 85.01954599564313
    rmse_N@multisine/step/rig#9: 259.46379420028586
    rmse_N@multisine/step/rig#10: 90.70308168864189
    rmse_N@multisine/step/rig#11: 165.59088287510093
    rmse_N@multisine/step/rig#12: 128.9929035263308
    rmse_N@multisine/step/rig#13: 326.29210286387996
    rmse_N@multisine/step/rig#14: 129.96292756558339
    rmse_N@multisine/step/rig#15: 130.3350944085482
    rmse_N@multisine/step/rig#16: 227.95695053444916
    rmse_N@multisine/step/rig#17: 102.04898314693779
    rmse_N@multisine/step/rig#18: 120.52324531920026
    rmse_N@multisine/step/rig#19: 162.95116056207078
    rmse_N@multisine/step/rig#20: 223.78744887585495
    rmse_N@multisine/step/rig#21: 333.7942104468701
    rmse_N@multisine/step/rig#22: 107.0898113489333
    rmse_N@multisine/step/rig#23: 166.9070982703242
    rmse_N@multisine/step/rig#24: 116.41736302084148
    rmse_N@multisine/step/rig#25: 257.1127055287721
    rmse_N@multisine/step/rig#26: 148.02689623247565
    rmse_N@multisine/step/rig#27: 90.2891865847205
    rmse_N@multisine/step/rig#28: 111.69013253350535
    rmse_N@multisine/step/rig#29: 240.82073406163465
    rmse_N@multisine/step/rig#30: 101.60062891029078
    rmse_N@multisine/step/rig#31: 154.431973500943
    rmse_N@multisine/random/rig#0: 180.9171743104616
    rmse_N@multisine/random/rig#1: 339.75496642677695
    rmse_N@multisine/random/rig#2: 240.41495995158323
    rmse_N@multisine/random/rig#3: 218.1333413652992
    rmse_N@multisine/random/rig#4: 331.5175880250606
    rmse_N@multisine/random/rig#5: 276.61336480607696
    rmse_N@multisine/random/rig#6: 287.3455222798581
    rmse_N@multisine/random/rig#7: 424.3134015412082
    rmse_N@multisine/random/rig#8: 239.2235914135077
    rmse_N@multisine/random/rig#9: 133.4199414344676
    rmse_N@multisine/random/rig#10: 408.5040465213667
    rmse_N@multisine/random/rig#11: 244.1554091602354
    rmse_N@multisine/random/rig#12: 190.66670691087512
    rmse_N@multisine/random/rig#13: 143.88840131627376
    rmse_N@multisine/random/rig#14: 348.8440520675967
    rmse_N@multisine/random/rig#15: 209.30463846829804
    rmse_N@multisine/random/rig#16: 128.39705772134207
    rmse_N@multisine/random/rig#17: 195.62424521186696
    rmse_N@multisine/random/rig#18: 113.85644214652932
    rmse_N@multisine/random/rig#19: 320.1001202349079
    rmse_N@multisine/random/rig#20: 126.2554194250865
    rmse_N@multisine/random/rig#21: 367.0613750810013
    rmse_N@multisine/random/rig#22: 371.79788826535275
    rmse_N@multisine/random/rig#23: 222.27747153811066
    rmse_N@multisine/random/rig#24: 330.86684887668173
    rmse_N@multisine/random/rig#25: 275.70900737895806
    rmse_N@multisine/random/rig#26: 108.15756608855406
    rmse_N@multisine/random/rig#27: 322.52953298738015
    rmse_N@multisine/random/rig#28: 270.1724689494644
    rmse_N@multisine/random/rig#29: 146.33723485636682
    rmse_N@multisine/random/rig#30: 116.8870790257361
    rmse_N@multisine/random/rig#31: 383.2333535207813
    peak_error_N@multisine/step/rig#0: 441.4305264942159
    peak_error_N@multisine/step/rig#1: 745.732780099328
    peak_error_N@multisine/step/rig#2: 1354.1475373234953
    peak_error_N@multisine/step/rig#3: 360.31806530757785
    peak_error_N@multisine/step/rig#4: 461.43037519522113
    peak_error_N@multisine/step/rig#5: 394.4293857326502
    peak_error_N@multisine/step/rig#6: 333.4717860777637
    peak_error_N@multisine/step/rig#7: 657.2901631175009
    peak_error_N@multisine/step/rig#8: 349.2876427184501
    peak_error_N@multisine/step/rig#9: 1190.5797968290626
    peak_error_N@multisine/step/rig#10: 292.4954174743689
    peak_error_N@multisine/step/rig#11: 493.86032793725917
    peak_error_N@multisine/step/rig#12: 467.6259942825127
    peak_error_N@multisine/step/rig#13: 1515.2471920919088
    peak_error_N@multisine/step/rig#14: 473.9821110851112
    peak_error_N@multisine/step/rig#15: 407.11013416968945
    peak_error_N@multisine/step/rig#16: 1038.2531055074778
    peak_error_N@multisine/step/rig#17: 479.30676021671457
    peak_error_N@multisine/step/rig#18: 481.5121330590846
    peak_error_N@multisine/step/rig#19: 462.1402420415625
    peak_error_N@multisine/step/rig#20: 916.6975854225038
    peak_error_N@multisine/step/rig#21: 1682.7363418860496
    peak_error_N@multisine/step/rig#22: 510.78130157428495
    peak_error_N@multisine/step/rig#23: 527.306050390167
    peak_error_N@multisine/step/rig#24: 382.3680936920482
    peak_error_N@multisine/step/rig#25: 1095.4732470685485
    peak_error_N@multisine/step/rig#26: 500.51807601687324
    peak_error_N@multisine/step/rig#27: 371.8595198422754
    peak_error_N@multisine/step/rig#28: 486.58265155910885
    peak_error_N@multisine/step/rig#29: 1056.792888487631
    peak_error_N@multisine/step/rig#30: 519.7960919718344
    peak_error_N@multisine/step/rig#31: 554.1293422512385
    peak_error_N@multisine/random/rig#0: 517.1113222441127
    peak_error_N@multisine/random/rig#1: 1222.0643882476097
    peak_error_N@multisine/random/rig#2: 822.670791185984
    peak_error_N@multisine/random/rig#3: 871.0250112762296
    peak_error_N@multisine/random/rig#4: 1148.5101682227414
    peak_error_N@multisine/random/rig#5: 1015.5563113604348
    peak_error_N@multisine/random/rig#6: 1202.6415372193896
    peak_error_N@multisine/random/rig#7: 1354.2107541230853
    peak_error_N@multisine/random/rig#8: 962.1240717116725
    peak_error_N@multisine/random/rig#9: 379.38056812407694
    peak_error_N@multisine/random/rig#10: 1352.1224191106194
    peak_error_N@multisine/random/rig#11: 799.5594996546179
    peak_error_N@multisine/random/rig#12: 631.2698391989416
    peak_error_N@multisine/random/rig#13: 578.4944536751318
    peak_error_N@multisine/random/rig#14: 1426.4631099822664
    peak_error_N@multisine/random/rig#15: 765.9490987616209
    peak_error_N@multisine/random/rig#16: 453.6294204207388
    peak_error_N@multisine/random/rig#17: 620.3150316220122
    peak_error_N@multisine/random/rig#18: 375.1605432495153
    peak_error_N@multisine/random/rig#19: 1293.9301295009045
    peak_error_N@multisine/random/rig#20: 397.31687148571564
    peak_error_N@multisine/random/rig#21: 1200.5572670115653
    peak_error_N@multisine/random/rig#22: 1087.5143774176904
    peak_error_N@multisine/random/rig#23: 622.1123937293437
    peak_error_N@multisine/random/rig#24: 1137.1588774771835
    peak_error_N@multisine/random/rig#25: 1009.9825195738376
    peak_error_N@multisine/random/rig#26: 348.98702608824533
    peak_error_N@multisine/random/rig#27: 976.807020772867
    peak_error_N@multisine/random/rig#28: 1214.2209588139394
    peak_error_N@multisine/random/rig#29: 571.1609836631396
    peak_error_N@multisine/random/rig#30: 361.4086199513081
    peak_error_N@multisine/random/rig#31: 1214.219896632325
    chattering_energy_V2@multisine/step/rig#0: 107.3176757746124
    chattering_energy_V2@multisine/step/rig#1: 122.54665932030767
    chattering_energy_V2@multisine/step/rig#2: 60.45438757414201
    chattering_energy_V2@multisine/step/rig#3: 78.26308489436819
    chattering_energy_V2@multisine/step/rig#4: 58.2058518153136
    chattering_energy_V2@multisine/step/rig#5: 253.41746832410834
    chattering_energy_V2@multisine/step/rig#6: 99.16009847180104
    chattering_energy_V2@multisine/step/rig#7: 65.27815319301399
    chattering_energy_V2@multisine/step/rig#8: 88.86227490846176
    chattering_energy_V2@multisine/step/rig#9: 81.26473242325022
    chattering_energy_V2@multisine/step/rig#10: 990.0847471975262
    chattering_energy_V2@multisine/step/rig#11: 72.91753219284534
    chattering_energy_V2@multisine/step/rig#12: 77.14777851580853
    chattering_energy_V2@multisine/step/rig#13: 86.61033032559533
    chattering_energy_V2@multisine/step/rig#14: 440.47709045565125
    chattering_energy_V2@multisine/step/rig#15: 61.80444138638547
    chattering_energy_V2@multisine/step/rig#16: 92.59530255936558
    chattering_energy_V2@multisine/step/rig#17: 54.31332913081477
    chattering_energy_V2@multisine/step/rig#18: 371.3067883283292
    chattering_energy_V2@multisine/step/rig#19: 66.96664465329141
    chattering_energy_V2@multisine/step/rig#20: 69.41706926617924
    chattering_energy_V2@multisine/step/rig#21: 929.0343642927463
    chattering_energy_V2@multisine/step/rig#22: 219.81881452380233
    chattering_energy_V2@multisine/step/rig#23: 65.20484043532807
    chattering_energy_V2@multisine/step/rig#24: 131.4189898611363
    chattering_energy_V2@multisine/step/rig#25: 69.83578048176736
    chattering_energy_V2@multisine/step/rig#26: 197.81639496574115
    chattering_energy_V2@multisine/step/rig#27: 75.12744342439431
    chattering_energy_V2@multisine/step/rig#28: 65.80485374550581
    chattering_energy_V2@multisine/step/rig#29: 128.79544175658228
    chattering_energy_V2@multisine/step/rig#30: 133.14593402252487
    chattering_energy_V2@multisine/step/rig#31: 101.96814008007607
    chattering_energy_V2@multisine/random/rig#0: 38.6184486722055
    chattering_energy_V2@multisine/random/rig#1: 26.384968310582597
    chattering_energy_V2@multisine/random/rig#2: 67.4902526065383
    chattering_energy_V2@multisine/random/rig#3: 23.50676276520995
    chattering_energy_V2@multisine/random/rig#4: 27.920386363151156
    chattering_energy_V2@multisine/random/rig#5: 27.962843697187015
    chattering_energy_V2@multisine/random/rig#6: 289.1818812331565
    chattering_energy_V2@multisine/random/rig#7: 38.44299672080561
    chattering_energy_V2@multisine/random/rig#8: 105.24766072593388
    chattering_energy_V2@multisine/random/rig#9: 21.868145150129802
    chattering_energy_V2@multisine/random/rig#10: 23.770607188577777
    chattering_energy_V2@multisine/random/rig#11: 23.803652124369023
    chattering_energy_V2@multisine/random/rig#12: 38.53774882642438
    chattering_energy_V2@multisine/random/rig#13: 856.9681403566885
    chattering_energy_V2@multisine/random/rig#14: 823.6122639692131
    chattering_energy_V2@multisine/random/rig#15: 1599.870232481633
    chattering_energy_V2@multisine/random/rig#16: 32.07330748508221
    chattering_energy_V2@multisine/random/rig#17: 25.686154391590367
    chattering_energy_V2@multisine/random/rig#18: 27.730478844381526
    chattering_energy_V2@multisine/random/rig#19: 24.753929260450818
    chattering_energy_V2@multisine/random/rig#20: 23.504423771474187
    chattering_energy_V2@multisine/random/rig#21: 24.86596832226472
    chattering_energy_V2@multisine/random/rig#22: 52.28727055559177
    chattering_energy_V2@multisine/random/rig#23: 23.28742652157035
    chattering_energy_V2@multisine/random/rig#24: 23.799573782967617
    chattering_energy_V2@multisine/random/rig#25: 28.823916815613295
    chattering_energy_V2@multisine/random/rig#26: 90.51598289899174
    chattering_energy_V2@multisine/random/rig#27: 20.345013359616992
    chattering_energy_V2@multisine/random/rig#28: 22.181071062936475
    chattering_energy_V2@multisine/random/rig#29: 34.91183738793493
    chattering_energy_V2@multisine/random/rig#30: 97.23602849204487
    chattering_energy_V2@multisine/random/rig#31: 22.775998752820236
    saturation_fraction@multisine/step/rig#0: 0.0
    saturation_fraction@multisine/step/rig#1: 0.0
    saturation_fraction@multisine/step/rig#2: 0.0
    saturation_fraction@multisine/step/rig#3: 0.0
    saturation_fraction@multisine/step/rig#4: 0.0
    saturation_fraction@multisine/step/rig#5: 0.0
    saturation_fraction@multisine/step/rig#6: 0.0
    saturation_fraction@multisine/step/rig#7: 0.0
    saturation_fraction@multisine/step/rig#8: 0.0
    saturation_fraction@multisine/step/rig#9: 0.0
    saturation_fraction@multisine/step/rig#10: 0.0
    saturation_fraction@multisine/step/rig#11: 0.0
    saturation_fraction@multisine/step/rig#12: 0.0
    saturation_fraction@multisine/step/rig#13: 0.0
    saturation_fraction@multisine/step/rig#14: 0.0
    saturation_fraction@multisine/step/rig#15: 0.0
    saturation_fraction@multisine/step/rig#16: 0.0
    saturation_fraction@multisine/step/rig#17: 0.0
    saturation_fraction@multisine/step/rig#18: 0.0
    saturation_fraction@multisine/step/rig#19: 0.0
    saturation_fraction@multisine/step/rig#20: 0.0
    saturation_fraction@multisine/step/rig#21: 0.0
    saturation_fraction@multisine/step/rig#22: 0.0
    saturation_fraction@multisine/step/rig#23: 0.0
    saturation_fraction@multisine/step/rig#24: 0.0
    saturation_fraction@multisine/step/rig#25: 0.0
    saturation_fraction@multisine/step/rig#26: 0.0
    saturation_fraction@multisine/step/rig#27: 0.0
    saturation_fraction@multisine/step/rig#28: 0.0
    saturation_fraction@multisine/step/rig#29: 0.0
    saturation_fraction@multisine/step/rig#30: 0.0
    saturation_fraction@multisine/step/rig#31: 0.0
    saturation_fraction@multisine/random/rig#0: 0.0
    saturation_fraction@multisine/random/rig#1: 0.0
    saturation_fraction@multisine/random/rig#2: 0.0
    saturation_fraction@multisine/random/rig#3: 0.0
    saturation_fraction@multisine/random/rig#4: 0.0
    saturation_fraction@multisine/random/rig#5: 0.0
    saturation_fraction@multisine/random/rig#6: 0.0
    saturation_fraction@multisine/random/rig#7: 0.0
    saturation_fraction@multisine/random/rig#8: 0.0
    saturation_fraction@multisine/random/rig#9: 0.0
    saturation_fraction@multisine/random/rig#10: 0.0
    saturation_fraction@multisine/random/rig#11: 0.0
    saturation_fraction@multisine/random/rig#12: 0.0
    saturation_fraction@multisine/random/rig#13: 0.0
    saturation_fraction@multisine/random/rig#14: 0.0
    saturation_fraction@multisine/random/rig#15: 0.0
    saturation_fraction@multisine/random/rig#16: 0.0
    saturation_fraction@multisine/random/rig#17: 0.0
    saturation_fraction@multisine/random/rig#18: 0.0
    saturation_fraction@multisine/random/rig#19: 0.0
    saturation_fraction@multisine/random/rig#20: 0.0
    saturation_fraction@multisine/random/rig#21: 0.0
    saturation_fraction@multisine/random/rig#22: 0.0
    saturation_fraction@multisine/random/rig#23: 0.0
    saturation_fraction@multisine/random/rig#24: 0.0
    saturation_fraction@multisine/random/rig#25: 0.0
    saturation_fraction@multisine/random/rig#26: 0.0
    saturation_fraction@multisine/random/rig#27: 0.0
    saturation_fraction@multisine/random/rig#28: 0.0
    saturation_fraction@multisine/random/rig#29: 0.0
    saturation_fraction@multisine/random/rig#30: 0.0
    saturation_fraction@multisine/random/rig#31: 0.0
    diverged@multisine/step/rig#0: 0.0
    diverged@multisine/step/rig#1: 0.0
    diverged@multisine/step/rig#2: 0.0
    diverged@multisine/step/rig#3: 0.0
    diverged@multisine/step/rig#4: 0.0
    diverged@multisine/step/rig#5: 0.0
    diverged@multisine/step/rig#6: 0.0
    diverged@multisine/step/rig#7: 0.0
    diverged@multisine/step/rig#8: 0.0
    diverged@multisine/step/rig#9: 0.0
    diverged@multisine/step/rig#10: 0.0
    diverged@multisine/step/rig#11: 0.0
    diverged@multisine/step/rig#12: 0.0
    diverged@multisine/step/rig#13: 0.0
    diverged@multisine/step/rig#14: 0.0
    diverged@multisine/step/rig#15: 0.0
    diverged@multisine/step/rig#16: 0.0
    diverged@multisine/step/rig#17: 0.0
    diverged@multisine/step/rig#18: 0.0
    diverged@multisine/step/rig#19: 0.0
    diverged@multisine/step/rig#20: 0.0
    diverged@multisine/step/rig#21: 0.0
    diverged@multisine/step/rig#22: 0.0
    diverged@multisine/step/rig#23: 0.0
    diverged@multisine/step/rig#24: 0.0
    diverged@multisine/step/rig#25: 0.0
    diverged@multisine/step/rig#26: 0.0
    diverged@multisine/step/rig#27: 0.0
    diverged@multisine/step/rig#28: 0.0
    diverged@multisine/step/rig#29: 0.0
    diverged@multisine/step/rig#30: 0.0
    diverged@multisine/step/rig#31: 0.0
    diverged@multisine/random/rig#0: 0.0
    diverged@multisine/random/rig#1: 0.0
    diverged@multisine/random/rig#2: 0.0
    diverged@multisine/random/rig#3: 0.0
    diverged@multisine/random/rig#4: 0.0
    diverged@multisine/random/rig#5: 0.0
    diverged@multisine/random/rig#6: 0.0
    diverged@multisine/random/rig#7: 0.0
    diverged@multisine/random/rig#8: 0.0
    diverged@multisine/random/rig#9: 0.0
    diverged@multisine/random/rig#10: 0.0
    diverged@multisine/random/rig#11: 0.0
    diverged@multisine/random/rig#12: 0.0
    diverged@multisine/random/rig#13: 0.0
    diverged@multisine/random/rig#14: 0.0
    diverged@multisine/random/rig#15: 0.0
    diverged@multisine/random/rig#16: 0.0
    diverged@multisine/random/rig#17: 0.0
    diverged@multisine/random/rig#18: 0.0
    diverged@multisine/random/rig#19: 0.0
    diverged@multisine/random/rig#20: 0.0
    diverged@multisine/random/rig#21: 0.0
    diverged@multisine/random/rig#22: 0.0
    diverged@multisine/random/rig#23: 0.0
    diverged@multisine/random/rig#24: 0.0
    diverged@multisine/random/rig#25: 0.0
    diverged@multisine/random/rig#26: 0.0
    diverged@multisine/random/rig#27: 0.0
    diverged@multisine/random/rig#28: 0.0
    diverged@multisine/random/rig#29: 0.0
    diverged@multisine/random/rig#30: 0.0
    diverged@multisine/random/rig#31: 0.0
  scenarios:
  - reference: multisine
    disturbance: step
    sensors: rig
    seed: 1
    uncertainty:
      n_plants: 32
      seed: 11
      include_nominal: true
  - reference: multisine
    disturbance: random
    sensors: rig
    seed: 2
    uncertainty:
      n_plants: 32
      seed: 12
      include_nominal: true
  duration_s: 2.0
  n_sub: 10
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.9863070802351154
    worst_vertex: B_p*2,C_ip*0.5,beta_e*0.7,m_p*0.9 at F0=10000 N
    neutral_modes: 2
    lmi_status: optimal
  q_margin_lmi:
    margin: 0.001465328291943049
    margin_eig: 0.0014653282919362602
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:2dbc03dc41e72114bdabfbd7536695f6ecf085a2cf5ce084b9f6a262355472b0
