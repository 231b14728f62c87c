# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 2
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 216.84467207473273
    unit: 1/s
  beta:
    value: 0.4256313118103244
    unit: N/s^2
  c1:
    value: 362.94628941021523
    unit: 1/s
  c2:
    value: 23.505899929562347
    unit: 1/s
  k1_bar:
    value: 274.37027348498896
    unit: 1/s^2
  k2_bar:
    value: 212.0848489225786
    unit: 1/s
  eps1:
    value: 8.631429573636276e-21
    unit: s^2
  eps2:
    value: 8.907236117024796e-28
    unit: m^2/N^2
  eps3:
    value: 0.9155995686871093
    unit: s^2/m^4
  phi:
    value: 3207.8199090444923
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
  source_revision: aff48b3dc8fe70b8b343fff8c9fe55638c5c977a
  created_utc: '2026-12-13T14:09:24Z'
  law_hash: sha256:ca104403dda6c4fd2802ac66bc434535d0fbd630317f7b4528e67a7b1b509894
  study: rasmc_robust
  study_hash: e19e548152aa8ea3
  trial: 366
  origin: nelder-mead
  optimizer: ipop-cmaes
  seed: 3
  objectives:
    rmse_cvar0.9: 148.8718057770498
  per_scenario:
    rmse_N@multisine/step/rig#0: 70.41999297217785
    rmse_N@multisine/step/rig#1: 78.74539221426632
    rmse_N@multisine/step/rig#2: 115.95845775200246
    rmse_N@multisine/step/rig#3: 64.13446938590218
    rmse_N@multisine/step/rig#4: 62.13224538567377
    rmse_N@multisine/step/rig#5: 90.00527616063259
    rmse_N@multisine/step/rig#6: 62.79063430943867
    rmse_N@multisine/step/rig#7: 91.94652584452237
    rmse_N@multisine/step/rig#8: 60.417146001737144
    rmse_N@multisine/step/rig#9: 101.15954405121283
    rmse_N@multisine/step/rig#10: 126.51495385362693
    rmse_N@multisine/step/rig#11: 86.47242510801811
    rmse_N@multisine/step/rig#12: 71.07237245285494
    rmse_N@multisine/step/rig#13: 119.57386294348146
    rmse_N@multisine/step/rig#14: 99.87142661190427
    rmse_N@multisine/step/rig#15: 83.73320809880045
    rmse_N@multisine/step/rig#16: 95.61744821118226
    rmse_N@multisine/step/rig#17: 70.41938068108963
    rmse_N@multisine/step/rig#18: 93.4845946898306
    rmse_N@multisine/step/rig#19: 84.71303697965612
    rmse_N@multisine/step/rig#20: 89.81372202305867
    rmse_N@multisine/step/rig#21: 151.8055588705206
    rmse_N@multisine/step/rig#22: 89.1071410354094
    rmse_N@multisine/step/rig#23: 90.06767918185038
    rmse_N@multisine/step/rig#24: 72.65599745722564
    rmse_N@multisine/step/rig#25: 97.57043506191735
    rmse_N@multisine/step/rig#26: 84.51190383014178
    rmse_N@multisine/step/rig#27: 63.22633887634633
    rmse_N@multisine/step/rig#28: 69.36219224768841
    rmse_N@multisine/step/rig#29: 95.39814508354705
    rmse_N@multisine/step/rig#30: 70.77885431469036
    rmse_N@multisine/step/rig#31: 82.66985501384723
    rmse_N@multisine/random/rig#0: 77.56277134195089
    rmse_N@multisine/random/rig#1: 125.7578026422689
    rmse_N@multisine/random/rig#2: 97.26194131452705
    rmse_N@multisine/random/rig#3: 76.53234304748659
    rmse_N@multisine/random/rig#4: 120.80412760559396
    rmse_N@multisine/random/rig#5: 99.2474855692816
    rmse_N@multisine/random/rig#6: 128.2178981966962
    rmse_N@multisine/random/rig#7: 152.13615178075474
    rmse_N@multisine/random/rig#8: 104.22573612516229
    rmse_N@multisine/random/rig#9: 62.81491047710929
    rmse_N@multisine/random/rig#10: 151.77840112509483
    rmse_N@multisine/random/rig#11: 100.26852392379082
    rmse_N@multisine/random/rig#12: 73.40331433215907
    rmse_N@multisine/random/rig#13: 123.95209253265566
    rmse_N@multisine/random/rig#14: 142.2733173642059
    rmse_N@multisine/random/rig#15: 159.11074381562503
    rmse_N@multisine/random/rig#16: 57.12535387233514
    rmse_N@multisine/random/rig#17: 84.51163407487661
    rmse_N@multisine/random/rig#18: 58.72763891548393
    rmse_N@multisine/random/rig#19: 110.91413082821653
    rmse_N@multisine/random/rig#20: 69.35314651631798
    rmse_N@multisine/random/rig#21: 141.0088146435576
    rmse_N@multisine/random/rig#22: 129.46982448863938
    rmse_N@multisine/random/rig#23: 93.09351491638509
    rmse_N@multisine/random/rig#24: 132.86731444873905
    rmse_N@multisine/random/rig#25: 96.33210631126377
    rmse_N@multisine/random/rig#26: 75.35917656297173
    rmse_N@multisine/random/rig#27: 128.82283867860522
    rmse_N@multisine/random/rig#28: 94.84716396122212
    rmse_N@multisine/random/rig#29: 64.23858216615974
    rmse_N@multisine/random/rig#30: 75.94104173182343
    rmse_N@multisine/random/rig#31: 143.98965283958978
    peak_error_N@multisine/step/rig#0: 360.30521584509825
    peak_error_N@multisine/step/rig#1: 480.8135562906373
    peak_error_N@multisine/step/rig#2: 689.4495307125144
    peak_error_N@multisine/step/rig#3: 332.03448818065954
    peak_error_N@multisine/step/rig#4: 361.2108267223198
    peak_error_N@multisine/step/rig#5: 398.6973401065825
    peak_error_N@multisine/step/rig#6: 331.0058117220815
    peak_error_N@multisine/step/rig#7: 436.2487867263335
    peak_error_N@multisine/step/rig#8: 305.0662322005496
    peak_error_N@multisine/step/rig#9: 582.3646668148886
    peak_error_N@multisine/step/rig#10: 426.7281359926237
    peak_error_N@multisine/step/rig#11: 353.6622187196608
    peak_error_N@multisine/step/rig#12: 369.44752009966396
    peak_error_N@multisine/step/rig#13: 725.4593583115056
    peak_error_N@multisine/step/rig#14: 360.09074612459153
    peak_error_N@multisine/step/rig#15: 360.97466282680034
    peak_error_N@multisine/step/rig#16: 588.2012682313816
    peak_error_N@multisine/step/rig#17: 410.77483264357306
    peak_error_N@multisine/step/rig#18: 367.65148614141526
    peak_error_N@multisine/step/rig#19: 355.30796024616484
    peak_error_N@multisine/step/rig#20: 498.35719531549694
    peak_error_N@multisine/step/rig#21: 830.1613592779722
    peak_error_N@multisine/step/rig#22: 373.9580144712363
    peak_error_N@multisine/step/rig#23: 394.46954554480544
    peak_error_N@multisine/step/rig#24: 330.13069836676914
    peak_error_N@multisine/step/rig#25: 453.45318447059435
    peak_error_N@multisine/step/rig#26: 376.4796800808781
    peak_error_N@multisine/step/rig#27: 361.8062200234526
    peak_error_N@multisine/step/rig#28: 403.463915368824
    peak_error_N@multisine/step/rig#29: 511.2971879848719
    peak_error_N@multisine/step/rig#30: 387.2984490534636
    peak_error_N@multisine/step/rig#31: 369.697704578708
    peak_error_N@multisine/random/rig#0: 278.6934387153906
    peak_error_N@multisine/random/rig#1: 517.2093581231584
    peak_error_N@multisine/random/rig#2: 400.9704690848457
    peak_error_N@multisine/random/rig#3: 339.07717512151794
    peak_error_N@multisine/random/rig#4: 422.0920507003866
    peak_error_N@multisine/random/rig#5: 408.1088459513212
    peak_error_N@multisine/random/rig#6: 523.3972581925027
    peak_error_N@multisine/random/rig#7: 518.11725123416
    peak_error_N@multisine/random/rig#8: 383.2819796925587
    peak_error_N@multisine/random/rig#9: 237.90504468903782
    peak_error_N@multisine/random/rig#10: 552.3943065750154
    peak_error_N@multisine/random/rig#11: 309.2620633523811
    peak_error_N@multisine/random/rig#12: 269.1332131440522
    peak_error_N@multisine/random/rig#13: 356.71779776560834
    peak_error_N@multisine/random/rig#14: 594.0456148780995
    peak_error_N@multisine/random/rig#15: 470.86938322418064
    peak_error_N@multisine/random/rig#16: 200.40713337745092
    peak_error_N@multisine/random/rig#17: 245.0270535997056
    peak_error_N@multisine/random/rig#18: 178.92193189125874
    peak_error_N@multisine/random/rig#19: 482.7173923593182
    peak_error_N@multisine/random/rig#20: 224.65367094956355
    peak_error_N@multisine/random/rig#21: 451.687060319754
    peak_error_N@multisine/random/rig#22: 398.7688398989776
    peak_error_N@multisine/random/rig#23: 275.92846437773824
    peak_error_N@multisine/random/rig#24: 448.32803569747557
    peak_error_N@multisine/random/rig#25: 374.9805758017792
    peak_error_N@multisine/random/rig#26: 281.88049246259106
    peak_error_N@multisine/random/rig#27: 389.5243617308488
    peak_error_N@multisine/random/rig#28: 530.4628980738053
    peak_error_N@multisine/random/rig#29: 266.72167272337174
    peak_error_N@multisine/random/rig#30: 256.9123647548108
    peak_error_N@multisine/random/rig#31: 535.6496674980644
    chattering_energy_V2@multisine/step/rig#0: 230.35057527708398
    chattering_energy_V2@multisine/step/rig#1: 303.535418505961
    chattering_energy_V2@multisine/step/rig#2: 94.67017484632534
    chattering_energy_V2@multisine/step/rig#3: 131.649109565286
    chattering_energy_V2@multisine/step/rig#4: 92.14082235503626
    chattering_energy_V2@multisine/step/rig#5: 1822.9841177023088
    chattering_energy_V2@multisine/step/rig#6: 205.92445967574866
    chattering_energy_V2@multisine/step/rig#7: 101.0423052643392
    chattering_energy_V2@multisine/step/rig#8: 167.40692667546156
    chattering_energy_V2@multisine/step/rig#9: 144.63238169489247
    chattering_energy_V2@multisine/step/rig#10: 5083.736536680846
    chattering_energy_V2@multisine/step/rig#11: 124.53740112094897
    chattering_energy_V2@multisine/step/rig#12: 132.52385063016587
    chattering_energy_V2@multisine/step/rig#13: 151.28180867391757
    chattering_energy_V2@multisine/step/rig#14: 2492.275781922252
    chattering_energy_V2@multisine/step/rig#15: 98.53667438504287
    chattering_energy_V2@multisine/step/rig#16: 166.8800184906095
    chattering_energy_V2@multisine/step/rig#17: 83.37747394883299
    chattering_energy_V2@multisine/step/rig#18: 2160.8727054517954
    chattering_energy_V2@multisine/step/rig#19: 108.14842463084321
    chattering_energy_V2@multisine/step/rig#20: 112.46091491668467
    chattering_energy_V2@multisine/step/rig#21: 4135.6110410271285
    chattering_energy_V2@multisine/step/rig#22: 1121.9545656826647
    chattering_energy_V2@multisine/step/rig#23: 106.21901863793003
    chattering_energy_V2@multisine/step/rig#24: 335.78563951480317
    chattering_energy_V2@multisine/step/rig#25: 112.32129947990211
    chattering_energy_V2@multisine/step/rig#26: 810.4922382649893
    chattering_energy_V2@multisine/step/rig#27: 133.76904135381565
    chattering_energy_V2@multisine/step/rig#28: 106.2986194202158
    chattering_energy_V2@multisine/step/rig#29: 318.54277126855084
    chattering_energy_V2@multisine/step/rig#30: 335.47493724429876
    chattering_energy_V2@multisine/step/rig#31: 205.5720731566258
    chattering_energy_V2@multisine/random/rig#0: 117.07653279929809
    chattering_energy_V2@multisine/random/rig#1: 60.316166699555694
    chattering_energy_V2@multisine/random/rig#2: 390.17671062522453
    chattering_energy_V2@multisine/random/rig#3: 50.318668934391575
    chattering_energy_V2@multisine/random/rig#4: 71.18121734235454
    chattering_energy_V2@multisine/random/rig#5: 63.780688547313275
    chattering_energy_V2@multisine/random/rig#6: 2873.407496283745
    chattering_energy_V2@multisine/random/rig#7: 119.89461456375523
    chattering_energy_V2@multisine/random/rig#8: 1051.6146056314756
    chattering_energy_V2@multisine/random/rig#9: 48.089338641705005
    chattering_energy_V2@multisine/random/rig#10: 51.87946950951843
    chattering_energy_V2@multisine/random/rig#11: 50.52966609279282
    chattering_energy_V2@multisine/random/rig#12: 115.19344299553468
    chattering_energy_V2@multisine/random/rig#13: 4597.998054436446
    chattering_energy_V2@multisine/random/rig#14: 4009.165742227525
    chattering_energy_V2@multisine/random/rig#15: 6362.025918987562
    chattering_energy_V2@multisine/random/rig#16: 82.3863229089585
    chattering_energy_V2@multisine/random/rig#17: 57.43332503075925
    chattering_energy_V2@multisine/random/rig#18: 67.94639645962508
    chattering_energy_V2@multisine/random/rig#19: 53.92212407479386
    chattering_energy_V2@multisine/random/rig#20: 53.59600459549035
    chattering_energy_V2@multisine/random/rig#21: 57.34228691624013
    chattering_energy_V2@multisine/random/rig#22: 207.05739806905925
    chattering_energy_V2@multisine/random/rig#23: 49.97497600089176
    chattering_energy_V2@multisine/random/rig#24: 50.986217091811895
    chattering_energy_V2@multisine/random/rig#25: 70.6537901143513
    chattering_energy_V2@multisine/random/rig#26: 897.8450049021775
    chattering_energy_V2@multisine/random/rig#27: 43.477435700250446
    chattering_energy_V2@multisine/random/rig#28: 48.134116076950164
    chattering_energy_V2@multisine/random/rig#29: 93.16076514666881
    chattering_energy_V2@multisine/random/rig#30: 1113.5119212696118
    chattering_energy_V2@multisine/random/rig#31: 49.893483697062756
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
  nominal_model_origin:
    source: docs/model.md §1 (paper Table 1)
certificates:
  violations: []
  sampled_data:
    sampled_data_certified: true
    spectral_radius_max: 0.9806534326924256
    worst_vertex: B_p*0.5,C_ip*5,beta_e*1.3,m_p*1.1 at F0=0 N
    neutral_modes: 2
    lmi_status: optimal
  q_margin_lmi:
    margin: 0.0036810879524943885
    margin_eig: 0.0036810879525015373
    positive_definite: true
    solver: CLARABEL
    status: optimal
checksum: sha256:b416306732a5ab34ebf8c600b3157491b55283c937b45be99c6a54ac0524055d
