# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum
# covers every byte of this file except the checksum line.
schema_version: 3
controller: rasmc
options: {}
sample_rate_hz: 1000.0
gains:
  h:
    value: 297.96266818385095
    unit: 1/s
  beta:
    value: 93.56441943977194
    unit: N/s^2
  c1:
    value: 51.55238059564714
    unit: 1/s
  c2:
    value: 11.776490346934978
    unit: 1/s
  k1_bar:
    value: 97810.95265946093
    unit: 1/s^2
  k2_bar:
    value: 13.083648349403301
    unit: 1/s
  eps1:
    value: 2.5852744668247205e-17
    unit: s^2
  eps2:
    value: 9.376764323667203e-23
    unit: m^2/N^2
  eps3:
    value: 9.880603192402331e-09
    unit: s^2/m^4
  phi:
    value: 1320.1240822870948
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
timing:
  delay_samples: 1
  sample_period_s: 0.001
provenance:
  toolkit_version: 0.1.0
  source_revision: 715eedb1d251ddf07955e99330836b1b133f589f
  created_utc: '2026-12-17T09:53:34Z'
  law_hash: sha256:ca104403dda6c4fd2802ac66bc434535d0fbd630317f7b4528e67a7b1b509894
  versions:
    python: 3.11.7
    numpy: 2.4.6
    scipy: 1.17.1
    numba: 0.68.1
    casadi: 3.8.2
    cvxpy: 1.9.4
    clarabel: 0.11.1
    optuna: 5.1.0
    cmaes: 0.13.1
    pandas: 3.1.2
  study: rasmc_robust
  study_hash: d9c9917ade69284e
  trial: 1957
  origin: nelder-mead
  optimizer: ipop-cmaes
  seed: 3
  objectives:
    rmse_cvar0.9: 232.94810118133213
  per_scenario:
    rmse_N@multisine/step/rig#0: 109.89802960667264
    rmse_N@multisine/step/rig#1: 115.41920299911155
    rmse_N@multisine/step/rig#2: 270.4559849703079
    rmse_N@multisine/step/rig#3: 139.45829045138763
    rmse_N@multisine/step/rig#4: 184.42513980568444
    rmse_N@multisine/step/rig#5: 94.52164780787912
    rmse_N@multisine/step/rig#6: 104.71377458624349
    rmse_N@multisine/step/rig#7: 184.50548111916834
    rmse_N@multisine/step/rig#8: 111.93025058169474
    rmse_N@multisine/step/rig#9: 208.8098811995356
    rmse_N@multisine/step/rig#10: 77.25739676885955
    rmse_N@multisine/step/rig#11: 152.92273799382656
    rmse_N@multisine/step/rig#12: 145.08360578590606
    rmse_N@multisine/step/rig#13: 256.7897785076372
    rmse_N@multisine/step/rig#14: 95.50932221119045
    rmse_N@multisine/step/rig#15: 213.29086227656256
    rmse_N@multisine/step/rig#16: 186.69019040689415
    rmse_N@multisine/step/rig#17: 187.97923463747898
    rmse_N@multisine/step/rig#18: 86.80032020166695
    rmse_N@multisine/step/rig#19: 173.24753151505303
    rmse_N@multisine/step/rig#20: 211.57728332422
    rmse_N@multisine/step/rig#21: 225.10687765019014
    rmse_N@multisine/step/rig#22: 89.64533066943491
    rmse_N@multisine/step/rig#23: 178.26981269470826
    rmse_N@multisine/step/rig#24: 104.93791360510171
    rmse_N@multisine/step/rig#25: 244.60604034087137
    rmse_N@multisine/step/rig#26: 101.71468246194732
    rmse_N@multisine/step/rig#27: 127.90144221697399
    rmse_N@multisine/step/rig#28: 136.29823587399224
    rmse_N@multisine/step/rig#29: 187.20140452073335
    rmse_N@multisine/step/rig#30: 108.0822728514099
    rmse_N@multisine/step/rig#31: 124.93443564996082
    rmse_N@multisine/random/rig#0: 55.74160044223112
    rmse_N@multisine/random/rig#1: 192.1175646862748
    rmse_N@multisine/random/rig#2: 55.73222854680672
    rmse_N@multisine/random/rig#3: 155.1943822278343
    rmse_N@multisine/random/rig#4: 69.71800100688297
    rmse_N@multisine/random/rig#5: 179.81076669578727
    rmse_N@multisine/random/rig#6: 188.57600942174633
    rmse_N@multisine/random/rig#7: 188.23952104246507
    rmse_N@multisine/random/rig#8: 57.000499690041096
    rmse_N@multisine/random/rig#9: 69.80295985844714
    rmse_N@multisine/random/rig#10: 198.99095920532017
    rmse_N@multisine/random/rig#11: 70.2363886046535
    rmse_N@multisine/random/rig#12: 101.92689051266721
    rmse_N@multisine/random/rig#13: 62.92817077034961
    rmse_N@multisine/random/rig#14: 189.31345303659396
    rmse_N@multisine/random/rig#15: 101.64047755076511
    rmse_N@multisine/random/rig#16: 57.15788256785235
    rmse_N@multisine/random/rig#17: 67.80909044576696
    rmse_N@multisine/random/rig#18: 60.76120961238283
    rmse_N@multisine/random/rig#19: 200.6366280500134
    rmse_N@multisine/random/rig#20: 63.72483760492936
    rmse_N@multisine/random/rig#21: 108.72292925089621
    rmse_N@multisine/random/rig#22: 156.82342565641733
    rmse_N@multisine/random/rig#23: 72.04118556971606
    rmse_N@multisine/random/rig#24: 83.93855788929294
    rmse_N@multisine/random/rig#25: 164.07281935801726
    rmse_N@multisine/random/rig#26: 55.5971174794183
    rmse_N@multisine/random/rig#27: 83.07694569034301
    rmse_N@multisine/random/rig#28: 172.1455860689668
    rmse_N@multisine/random/rig#29: 92.3354702754222
    rmse_N@multisine/random/rig#30: 43.361451640557796
    rmse_N@multisine/random/rig#31: 192.14993588974343
    peak_error_N@multisine/step/rig#0: 587.4996355862186
    peak_error_N@multisine/step/rig#1: 633.6392207173194
    peak_error_N@multisine/step/rig#2: 1171.0424715726003
    peak_error_N@multisine/step/rig#3: 673.7300014416778
    peak_error_N@multisine/step/rig#4: 761.1310338701933
    peak_error_N@multisine/step/rig#5: 560.0574347907241
    peak_error_N@multisine/step/rig#6: 531.4630370703817
    peak_error_N@multisine/step/rig#7: 891.1948245436461
    peak_error_N@multisine/step/rig#8: 633.9474744888366
    peak_error_N@multisine/step/rig#9: 879.9316435216842
    peak_error_N@multisine/step/rig#10: 418.7119924276685
    peak_error_N@multisine/step/rig#11: 743.5957051478326
    peak_error_N@multisine/step/rig#12: 660.3251200463765
    peak_error_N@multisine/step/rig#13: 945.3629378316618
    peak_error_N@multisine/step/rig#14: 509.0388079929089
    peak_error_N@multisine/step/rig#15: 887.5341672112318
    peak_error_N@multisine/step/rig#16: 825.7694646591026
    peak_error_N@multisine/step/rig#17: 859.251713694839
    peak_error_N@multisine/step/rig#18: 490.5649125959426
    peak_error_N@multisine/step/rig#19: 849.9004519993896
    peak_error_N@multisine/step/rig#20: 918.092198346043
    peak_error_N@multisine/step/rig#21: 744.2225256177444
    peak_error_N@multisine/step/rig#22: 470.01667570567565
    peak_error_N@multisine/step/rig#23: 840.6909726962085
    peak_error_N@multisine/step/rig#24: 545.5366674847428
    peak_error_N@multisine/step/rig#25: 979.4792884763247
    peak_error_N@multisine/step/rig#26: 507.04223213342993
    peak_error_N@multisine/step/rig#27: 644.9549370104451
    peak_error_N@multisine/step/rig#28: 636.9091933290765
    peak_error_N@multisine/step/rig#29: 727.815736622113
    peak_error_N@multisine/step/rig#30: 603.7819173396219
    peak_error_N@multisine/step/rig#31: 669.0476105017588
    peak_error_N@multisine/random/rig#0: 223.55423027397956
    peak_error_N@multisine/random/rig#1: 674.4343592859314
    peak_error_N@multisine/random/rig#2: 197.9792638416984
    peak_error_N@multisine/random/rig#3: 624.0189901002041
    peak_error_N@multisine/random/rig#4: 301.9617732849456
    peak_error_N@multisine/random/rig#5: 559.2489693387015
    peak_error_N@multisine/random/rig#6: 392.60194284445515
    peak_error_N@multisine/random/rig#7: 505.99644618290586
    peak_error_N@multisine/random/rig#8: 183.22174456680204
    peak_error_N@multisine/random/rig#9: 301.0246388530795
    peak_error_N@multisine/random/rig#10: 742.2583986040727
    peak_error_N@multisine/random/rig#11: 410.6290376629877
    peak_error_N@multisine/random/rig#12: 322.28953009303586
    peak_error_N@multisine/random/rig#13: 220.28554363457806
    peak_error_N@multisine/random/rig#14: 455.36269663244093
    peak_error_N@multisine/random/rig#15: 268.78024107467536
    peak_error_N@multisine/random/rig#16: 236.29594294913113
    peak_error_N@multisine/random/rig#17: 331.89784553590835
    peak_error_N@multisine/random/rig#18: 211.42720194690992
    peak_error_N@multisine/random/rig#19: 621.6653924522489
    peak_error_N@multisine/random/rig#20: 269.99082588430247
    peak_error_N@multisine/random/rig#21: 375.7731789329573
    peak_error_N@multisine/random/rig#22: 443.6358952105729
    peak_error_N@multisine/random/rig#23: 348.34387863873417
    peak_error_N@multisine/random/rig#24: 496.60054012374894
    peak_error_N@multisine/random/rig#25: 495.1789611644235
    peak_error_N@multisine/random/rig#26: 243.80458407535843
    peak_error_N@multisine/random/rig#27: 444.3851699976876
    peak_error_N@multisine/random/rig#28: 594.8455950933203
    peak_error_N@multisine/random/rig#29: 363.07738477527346
    peak_error_N@multisine/random/rig#30: 130.25474512576147
    peak_error_N@multisine/random/rig#31: 712.8781843747411
    chattering_energy_V2@multisine/step/rig#0: 11.785391643728984
    chattering_energy_V2@multisine/step/rig#1: 12.722841036890664
    chattering_energy_V2@multisine/step/rig#2: 11.625778112943934
    chattering_energy_V2@multisine/step/rig#3: 12.18390814704483
    chattering_energy_V2@multisine/step/rig#4: 11.236251132603787
    chattering_energy_V2@multisine/step/rig#5: 13.531704097951993
    chattering_energy_V2@multisine/step/rig#6: 11.800721022763389
    chattering_energy_V2@multisine/step/rig#7: 12.209716387148047
    chattering_energy_V2@multisine/step/rig#8: 11.263443372815459
    chattering_energy_V2@multisine/step/rig#9: 12.031032983432357
    chattering_energy_V2@multisine/step/rig#10: 13.201551766522941
    chattering_energy_V2@multisine/step/rig#11: 11.298391430189191
    chattering_energy_V2@multisine/step/rig#12: 11.865955392250115
    chattering_energy_V2@multisine/step/rig#13: 12.241627335182004
    chattering_energy_V2@multisine/step/rig#14: 11.663618530034578
    chattering_energy_V2@multisine/step/rig#15: 11.4591243301919
    chattering_energy_V2@multisine/step/rig#16: 12.875861746834415
    chattering_energy_V2@multisine/step/rig#17: 10.42761992543903
    chattering_energy_V2@multisine/step/rig#18: 12.65660006645903
    chattering_energy_V2@multisine/step/rig#19: 11.297611359699578
    chattering_energy_V2@multisine/step/rig#20: 12.809535269218083
    chattering_energy_V2@multisine/step/rig#21: 13.688626125136416
    chattering_energy_V2@multisine/step/rig#22: 12.863163733136751
    chattering_energy_V2@multisine/step/rig#23: 11.490280173745354
    chattering_energy_V2@multisine/step/rig#24: 12.328596327146974
    chattering_energy_V2@multisine/step/rig#25: 12.96241574370201
    chattering_energy_V2@multisine/step/rig#26: 12.393131870395722
    chattering_energy_V2@multisine/step/rig#27: 11.550668792772088
    chattering_energy_V2@multisine/step/rig#28: 11.648222950880157
    chattering_energy_V2@multisine/step/rig#29: 13.236027630265566
    chattering_energy_V2@multisine/step/rig#30: 12.377128121928862
    chattering_energy_V2@multisine/step/rig#31: 11.512106855815011
    chattering_energy_V2@multisine/random/rig#0: 6.993550299600975
    chattering_energy_V2@multisine/random/rig#1: 7.256715802847883
    chattering_energy_V2@multisine/random/rig#2: 7.5402141424933165
    chattering_energy_V2@multisine/random/rig#3: 7.2942473457597075
    chattering_energy_V2@multisine/random/rig#4: 6.605752173929424
    chattering_energy_V2@multisine/random/rig#5: 7.486039853143904
    chattering_energy_V2@multisine/random/rig#6: 7.835227712141995
    chattering_energy_V2@multisine/random/rig#7: 7.577857255481327
    chattering_energy_V2@multisine/random/rig#8: 7.563508442418932
    chattering_energy_V2@multisine/random/rig#9: 6.423742804696957
    chattering_energy_V2@multisine/random/rig#10: 7.013381193967258
    chattering_energy_V2@multisine/random/rig#11: 7.110901277666406
    chattering_energy_V2@multisine/random/rig#12: 6.906335682449219
    chattering_energy_V2@multisine/random/rig#13: 7.73759086459489
    chattering_energy_V2@multisine/random/rig#14: 7.926205995047922
    chattering_energy_V2@multisine/random/rig#15: 7.8831121333340946
    chattering_energy_V2@multisine/random/rig#16: 7.0718631328585015
    chattering_energy_V2@multisine/random/rig#17: 6.915440840918125
    chattering_energy_V2@multisine/random/rig#18: 6.724755389593738
    chattering_energy_V2@multisine/random/rig#19: 7.244923466362637
    chattering_energy_V2@multisine/random/rig#20: 6.474075709539308
    chattering_energy_V2@multisine/random/rig#21: 6.929275903655933
    chattering_energy_V2@multisine/random/rig#22: 7.243746570679045
    chattering_energy_V2@multisine/random/rig#23: 6.790544982129012
    chattering_energy_V2@multisine/random/rig#24: 6.8826160865806125
    chattering_energy_V2@multisine/random/rig#25: 7.183712314028057
    chattering_energy_V2@multisine/random/rig#26: 7.114369650016093
    chattering_energy_V2@multisine/random/rig#27: 6.647230688383439
    chattering_energy_V2@multisine/random/rig#28: 6.843257589152395
    chattering_energy_V2@multisine/random/rig#29: 7.521579238240408
    chattering_energy_V2@multisine/random/rig#30: 7.083689384966597
    chattering_energy_V2@multisine/random/rig#31: 7.191574559324818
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
    spectral_radius_max: 0.9881544394846346
    worst_vertex: B_p*0.5,C_ip*0.5,beta_e*0.7,m_p*1.1 at F0=10000 N
    neutral_modes: 3
    lmi_status: infeasible
    delay_samples: 1
    gain_margin_dB: 5.66427077566177
    gain_margin_low_dB: null
    phase_margin_deg: 34.517184838477775
    delay_margin_samples: 1.0002176459145218
    crossover_Hz: 95.86020541369807
    margins_valid: true
    requirements:
      spectral_radius_max: 0.9999
      gain_margin_dB: 4.0
      phase_margin_deg: 30.0
      delay_margin_samples: 1.0
  q_margin_lmi:
    margin: -0.02118991990995736
    margin_eig: -0.021189919910069435
    positive_definite: false
    solver: CLARABEL
    status: optimal
    required: false
checksum: sha256:9cc11970037ececeeb6e51078207112d9f77b32ef2689a60c99d4b37f3e0c830
