controller: rasmc
options: {}
gains:
  h: 914.8624225979624
  beta: 0.5434703748197741
  c1: 439.06125095711025
  c2: 44.90363057506893
  k1_bar: 126.8396390067732
  k2_bar: 756.1289783401594
  eps1: 0.0
  eps2: 0.0
  eps3: 0.0
  phi: 0.0
study: quickstart
trial: 35
objectives:
  rmse_mean: 11.289973045291855
