# Transcribed from the paper's appendix tables (numbers only). Each cell names the table, its
# subtable, row and task, and `match`: the sweep group/axis values of the same setting in
# presets/sweeps/table<N>.yaml, which `primacy report` uses to put the paper's number beside ours.
source: 'Mind the Model, Not the Agent (appendix Tables 9, 11-14): final returns, point estimate and 95% CI over 5 seeds, MuJoCo -v2 tasks'
captions:
  '9': Comparison between MBPO with and without model reset under different model UTD ratios. We show the point estimates and 95\% confidence interval. The results are evaluated over 5 random seeds.
  '11': Performance comparison between MBPO and MBPO with model reset, considering different ensemble sizes. We also include the performance improvement achieved by using model reset.
  '12': Performance comparison between MBPO and MBPO with different parts of the network reset. The results are evaluated by 5 runs.
  '13': Performance comparison between MBPO and MBPO with different numbers of reset ensemble members. The results are evaluated by 5 runs.
  '14': Performance comparison of MBPO and MBPO with different reset intervals. The results are evaluated by 5 runs.
cells:
- table: '9'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: without reset
  task: HalfCheetah
  mean: 10893.0
  lo: 10077.0
  hi: 11231.0
  bold: true
  match:
    model.utd_mult: 1
    reset.target: none
- table: '9'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: without reset
  task: Hopper
  mean: 3455.0
  lo: 3378.0
  hi: 3588.0
  bold: false
  match:
    model.utd_mult: 1
    reset.target: none
- table: '9'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: without reset
  task: Walker2d
  mean: 3812.0
  lo: 2938.0
  hi: 4324.0
  bold: true
  match:
    model.utd_mult: 1
    reset.target: none
- table: '9'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: without reset
  task: Humanoid
  mean: 4012.0
  lo: 3885.0
  hi: 4311.0
  bold: true
  match:
    model.utd_mult: 1
    reset.target: none
- table: '9'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: with reset
  task: HalfCheetah
  mean: 10024.0
  lo: 10003.0
  hi: 11032.0
  bold: false
  match:
    model.utd_mult: 1
    reset.target: model
- table: '9'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: with reset
  task: Hopper
  mean: 3588.0
  lo: 3471.0
  hi: 3631.0
  bold: true
  match:
    model.utd_mult: 1
    reset.target: model
- table: '9'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: with reset
  task: Walker2d
  mean: 3612.0
  lo: 2435.0
  hi: 3921.0
  bold: false
  match:
    model.utd_mult: 1
    reset.target: model
- table: '9'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: with reset
  task: Humanoid
  mean: 3123.0
  lo: 2683.0
  hi: 3312.0
  bold: false
  match:
    model.utd_mult: 1
    reset.target: model
- table: '9'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: without reset
  task: HalfCheetah
  mean: 11093.0
  lo: 10745.0
  hi: 11543.0
  bold: true
  match:
    model.utd_mult: 2
    reset.target: none
- table: '9'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: without reset
  task: Hopper
  mean: 3345.0
  lo: 2878.0
  hi: 3744.0
  bold: false
  match:
    model.utd_mult: 2
    reset.target: none
- table: '9'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: without reset
  task: Walker2d
  mean: 4133.0
  lo: 3974.0
  hi: 4275.0
  bold: true
  match:
    model.utd_mult: 2
    reset.target: none
- table: '9'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: without reset
  task: Humanoid
  mean: 4452.0
  lo: 4382.0
  hi: 4521.0
  bold: true
  match:
    model.utd_mult: 2
    reset.target: none
- table: '9'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: with reset
  task: HalfCheetah
  mean: 10937.0
  lo: 10023.0
  hi: 11832.0
  bold: false
  match:
    model.utd_mult: 2
    reset.target: model
- table: '9'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: with reset
  task: Hopper
  mean: 3643.0
  lo: 3526.0
  hi: 3825.0
  bold: true
  match:
    model.utd_mult: 2
    reset.target: model
- table: '9'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: with reset
  task: Walker2d
  mean: 3910.0
  lo: 3879.0
  hi: 3984.0
  bold: false
  match:
    model.utd_mult: 2
    reset.target: model
- table: '9'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: with reset
  task: Humanoid
  mean: 3904.0
  lo: 3895.0
  hi: 3921.0
  bold: false
  match:
    model.utd_mult: 2
    reset.target: model
- table: '9'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: without reset
  task: HalfCheetah
  mean: 11783.0
  lo: 10121.0
  hi: 11984.0
  bold: true
  match:
    model.utd_mult: 5
    reset.target: none
- table: '9'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: without reset
  task: Hopper
  mean: 2374.0
  lo: 1143.0
  hi: 3792.0
  bold: false
  match:
    model.utd_mult: 5
    reset.target: none
- table: '9'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: without reset
  task: Walker2d
  mean: 3997.0
  lo: 3849.0
  hi: 4210.0
  bold: false
  match:
    model.utd_mult: 5
    reset.target: none
- table: '9'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: without reset
  task: Humanoid
  mean: 3546.0
  lo: 2478.0
  hi: 3901.0
  bold: false
  match:
    model.utd_mult: 5
    reset.target: none
- table: '9'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: with reset
  task: HalfCheetah
  mean: 11393.0
  lo: 11359.0
  hi: 12004.0
  bold: false
  match:
    model.utd_mult: 5
    reset.target: model
- table: '9'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: with reset
  task: Hopper
  mean: 3781.0
  lo: 2988.0
  hi: 4206.0
  bold: true
  match:
    model.utd_mult: 5
    reset.target: model
- table: '9'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: with reset
  task: Walker2d
  mean: 4128.0
  lo: 4011.0
  hi: 4341.0
  bold: true
  match:
    model.utd_mult: 5
    reset.target: model
- table: '9'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: with reset
  task: Humanoid
  mean: 4321.0
  lo: 3894.0
  hi: 4784.0
  bold: true
  match:
    model.utd_mult: 5
    reset.target: model
- table: '9'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: without reset
  task: HalfCheetah
  mean: 11847.0
  lo: 10384.0
  hi: 12483.0
  bold: true
  match:
    model.utd_mult: 10
    reset.target: none
- table: '9'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: without reset
  task: Hopper
  mean: 2631.0
  lo: 1935.0
  hi: 3120.0
  bold: false
  match:
    model.utd_mult: 10
    reset.target: none
- table: '9'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: without reset
  task: Walker2d
  mean: 2398.0
  lo: 943.0
  hi: 3782.0
  bold: false
  match:
    model.utd_mult: 10
    reset.target: none
- table: '9'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: without reset
  task: Humanoid
  mean: 3135.0
  lo: 2916.0
  hi: 3289.0
  bold: false
  match:
    model.utd_mult: 10
    reset.target: none
- table: '9'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: with reset
  task: HalfCheetah
  mean: 11748.0
  lo: 11543.0
  hi: 11894.0
  bold: false
  match:
    model.utd_mult: 10
    reset.target: model
- table: '9'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: with reset
  task: Hopper
  mean: 3123.0
  lo: 3024.0
  hi: 3361.0
  bold: true
  match:
    model.utd_mult: 10
    reset.target: model
- table: '9'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: with reset
  task: Walker2d
  mean: 3266.0
  lo: 2411.0
  hi: 4053.0
  bold: true
  match:
    model.utd_mult: 10
    reset.target: model
- table: '9'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: with reset
  task: Humanoid
  mean: 4104.0
  lo: 4023.0
  hi: 4254.0
  bold: true
  match:
    model.utd_mult: 10
    reset.target: model
- table: '11'
  subtable: a
  subtable_title: ensemble size = 1
  row: without reset
  task: HalfCheetah
  mean: 9878.0
  lo: 9805.0
  hi: 9927.0
  bold: false
  match:
    model.members+model.elites: 1+1
    reset.target: none
- table: '11'
  subtable: a
  subtable_title: ensemble size = 1
  row: without reset
  task: Hopper
  mean: 2374.0
  lo: 1644.0
  hi: 3389.0
  bold: false
  match:
    model.members+model.elites: 1+1
    reset.target: none
- table: '11'
  subtable: a
  subtable_title: ensemble size = 1
  row: without reset
  task: Walker2d
  mean: 1722.0
  lo: 874.0
  hi: 3489.0
  bold: false
  match:
    model.members+model.elites: 1+1
    reset.target: none
- table: '11'
  subtable: a
  subtable_title: ensemble size = 1
  row: without reset
  task: Humanoid
  mean: 2034.0
  lo: 1975.0
  hi: 2189.0
  bold: false
  match:
    model.members+model.elites: 1+1
    reset.target: none
- table: '11'
  subtable: a
  subtable_title: ensemble size = 1
  row: with reset
  task: HalfCheetah
  mean: 10018.0
  lo: 9980.0
  hi: 10014.0
  bold: true
  match:
    model.members+model.elites: 1+1
    reset.target: model
- table: '11'
  subtable: a
  subtable_title: ensemble size = 1
  row: with reset
  task: Hopper
  mean: 2516.0
  lo: 2138.0
  hi: 2989.0
  bold: true
  match:
    model.members+model.elites: 1+1
    reset.target: model
- table: '11'
  subtable: a
  subtable_title: ensemble size = 1
  row: with reset
  task: Walker2d
  mean: 2512.0
  lo: 1435.0
  hi: 4421.0
  bold: true
  match:
    model.members+model.elites: 1+1
    reset.target: model
- table: '11'
  subtable: a
  subtable_title: ensemble size = 1
  row: with reset
  task: Humanoid
  mean: 3123.0
  lo: 2683.0
  hi: 3312.0
  bold: true
  match:
    model.members+model.elites: 1+1
    reset.target: model
- table: '11'
  subtable: b
  subtable_title: ensemble size = 3
  row: without reset
  task: HalfCheetah
  mean: 10093.0
  lo: 9645.0
  hi: 11043.0
  bold: true
  match:
    model.members+model.elites: 3+3
    reset.target: none
- table: '11'
  subtable: b
  subtable_title: ensemble size = 3
  row: without reset
  task: Hopper
  mean: 2441.0
  lo: 1907.0
  hi: 3157.0
  bold: false
  match:
    model.members+model.elites: 3+3
    reset.target: none
- table: '11'
  subtable: b
  subtable_title: ensemble size = 3
  row: without reset
  task: Walker2d
  mean: 2133.0
  lo: 1074.0
  hi: 2901.0
  bold: false
  match:
    model.members+model.elites: 3+3
    reset.target: none
- table: '11'
  subtable: b
  subtable_title: ensemble size = 3
  row: without reset
  task: Humanoid
  mean: 2253.0
  lo: 2041.0
  hi: 2113.0
  bold: false
  match:
    model.members+model.elites: 3+3
    reset.target: none
- table: '11'
  subtable: b
  subtable_title: ensemble size = 3
  row: with reset
  task: HalfCheetah
  mean: 10024.0
  lo: 9983.0
  hi: 10384.0
  bold: false
  match:
    model.members+model.elites: 3+3
    reset.target: model
- table: '11'
  subtable: b
  subtable_title: ensemble size = 3
  row: with reset
  task: Hopper
  mean: 3623.0
  lo: 3378.0
  hi: 3896.0
  bold: true
  match:
    model.members+model.elites: 3+3
    reset.target: model
- table: '11'
  subtable: b
  subtable_title: ensemble size = 3
  row: with reset
  task: Walker2d
  mean: 2841.0
  lo: 1879.0
  hi: 3788.0
  bold: true
  match:
    model.members+model.elites: 3+3
    reset.target: model
- table: '11'
  subtable: b
  subtable_title: ensemble size = 3
  row: with reset
  task: Humanoid
  mean: 2527.0
  lo: 2389.0
  hi: 2760.0
  bold: true
  match:
    model.members+model.elites: 3+3
    reset.target: model
- table: '11'
  subtable: c
  subtable_title: ensemble size = 5
  row: without reset
  task: HalfCheetah
  mean: 10183.0
  lo: 8979.0
  hi: 11244.0
  bold: true
  match:
    model.members+model.elites: 5+5
    reset.target: none
- table: '11'
  subtable: c
  subtable_title: ensemble size = 5
  row: without reset
  task: Hopper
  mean: 2811.0
  lo: 1908.0
  hi: 3801.0
  bold: false
  match:
    model.members+model.elites: 5+5
    reset.target: none
- table: '11'
  subtable: c
  subtable_title: ensemble size = 5
  row: without reset
  task: Walker2d
  mean: 1977.0
  lo: 1159.0
  hi: 2958.0
  bold: false
  match:
    model.members+model.elites: 5+5
    reset.target: none
- table: '11'
  subtable: c
  subtable_title: ensemble size = 5
  row: without reset
  task: Humanoid
  mean: 2898.0
  lo: 2801.0
  hi: 3040.0
  bold: false
  match:
    model.members+model.elites: 5+5
    reset.target: none
- table: '11'
  subtable: c
  subtable_title: ensemble size = 5
  row: with reset
  task: HalfCheetah
  mean: 10014.0
  lo: 9043.0
  hi: 12013.0
  bold: false
  match:
    model.members+model.elites: 5+5
    reset.target: model
- table: '11'
  subtable: c
  subtable_title: ensemble size = 5
  row: with reset
  task: Hopper
  mean: 3342.0
  lo: 3207.0
  hi: 3398.0
  bold: true
  match:
    model.members+model.elites: 5+5
    reset.target: model
- table: '11'
  subtable: c
  subtable_title: ensemble size = 5
  row: with reset
  task: Walker2d
  mean: 2301.0
  lo: 1309.0
  hi: 3928.0
  bold: true
  match:
    model.members+model.elites: 5+5
    reset.target: model
- table: '11'
  subtable: c
  subtable_title: ensemble size = 5
  row: with reset
  task: Humanoid
  mean: 3218.0
  lo: 3178.0
  hi: 3301.0
  bold: true
  match:
    model.members+model.elites: 5+5
    reset.target: model
- table: '11'
  subtable: d
  subtable_title: ensemble size = 7
  row: without reset
  task: HalfCheetah
  mean: 11847.0
  lo: 10384.0
  hi: 12483.0
  bold: true
  match:
    model.members+model.elites: 7+5
    reset.target: none
- table: '11'
  subtable: d
  subtable_title: ensemble size = 7
  row: without reset
  task: Hopper
  mean: 2631.0
  lo: 1935.0
  hi: 3120.0
  bold: false
  match:
    model.members+model.elites: 7+5
    reset.target: none
- table: '11'
  subtable: d
  subtable_title: ensemble size = 7
  row: without reset
  task: Walker2d
  mean: 2398.0
  lo: 943.0
  hi: 3782.0
  bold: false
  match:
    model.members+model.elites: 7+5
    reset.target: none
- table: '11'
  subtable: d
  subtable_title: ensemble size = 7
  row: without reset
  task: Humanoid
  mean: 3135.0
  lo: 2916.0
  hi: 3289.0
  bold: false
  match:
    model.members+model.elites: 7+5
    reset.target: none
- table: '11'
  subtable: d
  subtable_title: ensemble size = 7
  row: with reset
  task: HalfCheetah
  mean: 11748.0
  lo: 11543.0
  hi: 11894.0
  bold: false
  match:
    model.members+model.elites: 7+5
    reset.target: model
- table: '11'
  subtable: d
  subtable_title: ensemble size = 7
  row: with reset
  task: Hopper
  mean: 3123.0
  lo: 3024.0
  hi: 3361.0
  bold: true
  match:
    model.members+model.elites: 7+5
    reset.target: model
- table: '11'
  subtable: d
  subtable_title: ensemble size = 7
  row: with reset
  task: Walker2d
  mean: 3266.0
  lo: 2411.0
  hi: 4053.0
  bold: true
  match:
    model.members+model.elites: 7+5
    reset.target: model
- table: '11'
  subtable: d
  subtable_title: ensemble size = 7
  row: with reset
  task: Humanoid
  mean: 4104.0
  lo: 4023.0
  hi: 4254.0
  bold: true
  match:
    model.members+model.elites: 7+5
    reset.target: model
- table: '12'
  subtable: ''
  subtable_title: ''
  row: without reset
  task: HalfCheetah
  mean: 11847.0
  lo: 10384.0
  hi: 12483.0
  bold: true
  match:
    group: no_reset
- table: '12'
  subtable: ''
  subtable_title: ''
  row: without reset
  task: Hopper
  mean: 2631.0
  lo: 1935.0
  hi: 3120.0
  bold: false
  match:
    group: no_reset
- table: '12'
  subtable: ''
  subtable_title: ''
  row: without reset
  task: Walker2d
  mean: 2398.0
  lo: 943.0
  hi: 3782.0
  bold: false
  match:
    group: no_reset
- table: '12'
  subtable: ''
  subtable_title: ''
  row: without reset
  task: Humanoid
  mean: 3135.0
  lo: 2916.0
  hi: 3289.0
  bold: false
  match:
    group: no_reset
- table: '12'
  subtable: ''
  subtable_title: ''
  row: reset first layers
  task: HalfCheetah
  mean: 11523.0
  lo: 11072.0
  hi: 12079.0
  bold: false
  match:
    group: reset
    reset.layers: first:2
- table: '12'
  subtable: ''
  subtable_title: ''
  row: reset first layers
  task: Hopper
  mean: 2241.0
  lo: 1519.0
  hi: 3146.0
  bold: false
  match:
    group: reset
    reset.layers: first:2
- table: '12'
  subtable: ''
  subtable_title: ''
  row: reset first layers
  task: Walker2d
  mean: 2978.0
  lo: 2386.0
  hi: 3479.0
  bold: false
  match:
    group: reset
    reset.layers: first:2
- table: '12'
  subtable: ''
  subtable_title: ''
  row: reset first layers
  task: Humanoid
  mean: 3749.0
  lo: 3617.0
  hi: 3879.0
  bold: false
  match:
    group: reset
    reset.layers: first:2
- table: '12'
  subtable: ''
  subtable_title: ''
  row: reset last layers
  task: HalfCheetah
  mean: 11748.0
  lo: 11543.0
  hi: 11894.0
  bold: false
  match:
    group: reset
    reset.layers: last:2
- table: '12'
  subtable: ''
  subtable_title: ''
  row: reset last layers
  task: Hopper
  mean: 3123.0
  lo: 3024.0
  hi: 3361.0
  bold: true
  match:
    group: reset
    reset.layers: last:2
- table: '12'
  subtable: ''
  subtable_title: ''
  row: reset last layers
  task: Walker2d
  mean: 3266.0
  lo: 2411.0
  hi: 4053.0
  bold: true
  match:
    group: reset
    reset.layers: last:2
- table: '12'
  subtable: ''
  subtable_title: ''
  row: reset last layers
  task: Humanoid
  mean: 4104.0
  lo: 4023.0
  hi: 4254.0
  bold: true
  match:
    group: reset
    reset.layers: last:2
- table: '12'
  subtable: ''
  subtable_title: ''
  row: random reset
  task: HalfCheetah
  mean: 10274.0
  lo: 8476.0
  hi: 11793.0
  bold: false
  match:
    group: reset
    reset.layers: random:2
- table: '12'
  subtable: ''
  subtable_title: ''
  row: random reset
  task: Hopper
  mean: 2183.0
  lo: 894.0
  hi: 3271.0
  bold: false
  match:
    group: reset
    reset.layers: random:2
- table: '12'
  subtable: ''
  subtable_title: ''
  row: random reset
  task: Walker2d
  mean: 1748.0
  lo: 1103.0
  hi: 2375.0
  bold: false
  match:
    group: reset
    reset.layers: random:2
- table: '12'
  subtable: ''
  subtable_title: ''
  row: random reset
  task: Humanoid
  mean: 2145.0
  lo: 2017.0
  hi: 2318.0
  bold: false
  match:
    group: reset
    reset.layers: random:2
- table: '13'
  subtable: ''
  subtable_title: ''
  row: without reset
  task: HalfCheetah
  mean: 11847.0
  lo: 10384.0
  hi: 12483.0
  bold: true
  match:
    group: no_reset
- table: '13'
  subtable: ''
  subtable_title: ''
  row: without reset
  task: Hopper
  mean: 2631.0
  lo: 1935.0
  hi: 3120.0
  bold: false
  match:
    group: no_reset
- table: '13'
  subtable: ''
  subtable_title: ''
  row: without reset
  task: Walker2d
  mean: 2398.0
  lo: 943.0
  hi: 3782.0
  bold: false
  match:
    group: no_reset
- table: '13'
  subtable: ''
  subtable_title: ''
  row: without reset
  task: Humanoid
  mean: 3135.0
  lo: 2916.0
  hi: 3289.0
  bold: false
  match:
    group: no_reset
- table: '13'
  subtable: ''
  subtable_title: ''
  row: reset 1 member
  task: HalfCheetah
  mean: 11523.0
  lo: 11072.0
  hi: 12079.0
  bold: false
  match:
    group: reset
    reset.members: 1
- table: '13'
  subtable: ''
  subtable_title: ''
  row: reset 1 member
  task: Hopper
  mean: 2647.0
  lo: 1688.0
  hi: 3371.0
  bold: false
  match:
    group: reset
    reset.members: 1
- table: '13'
  subtable: ''
  subtable_title: ''
  row: reset 1 member
  task: Walker2d
  mean: 2817.0
  lo: 1249.0
  hi: 3718.0
  bold: false
  match:
    group: reset
    reset.members: 1
- table: '13'
  subtable: ''
  subtable_title: ''
  row: reset 1 member
  task: Humanoid
  mean: 3301.0
  lo: 3006.0
  hi: 3538.0
  bold: false
  match:
    group: reset
    reset.members: 1
- table: '13'
  subtable: ''
  subtable_title: ''
  row: reset 3 members
  task: HalfCheetah
  mean: 11525.0
  lo: 10938.0
  hi: 11974.0
  bold: false
  match:
    group: reset
    reset.members: 3
- table: '13'
  subtable: ''
  subtable_title: ''
  row: reset 3 members
  task: Hopper
  mean: 2718.0
  lo: 2481.0
  hi: 3364.0
  bold: false
  match:
    group: reset
    reset.members: 3
- table: '13'
  subtable: ''
  subtable_title: ''
  row: reset 3 members
  task: Walker2d
  mean: 3219.0
  lo: 1283.0
  hi: 3504.0
  bold: false
  match:
    group: reset
    reset.members: 3
- table: '13'
  subtable: ''
  subtable_title: ''
  row: reset 3 members
  task: Humanoid
  mean: 3571.0
  lo: 3210.0
  hi: 3741.0
  bold: false
  match:
    group: reset
    reset.members: 3
- table: '13'
  subtable: ''
  subtable_title: ''
  row: reset 5 members
  task: HalfCheetah
  mean: 11501.0
  lo: 11473.0
  hi: 11892.0
  bold: false
  match:
    group: reset
    reset.members: 5
- table: '13'
  subtable: ''
  subtable_title: ''
  row: reset 5 members
  task: Hopper
  mean: 3018.0
  lo: 2741.0
  hi: 3201.0
  bold: false
  match:
    group: reset
    reset.members: 5
- table: '13'
  subtable: ''
  subtable_title: ''
  row: reset 5 members
  task: Walker2d
  mean: 3256.0
  lo: 2684.0
  hi: 3658.0
  bold: false
  match:
    group: reset
    reset.members: 5
- table: '13'
  subtable: ''
  subtable_title: ''
  row: reset 5 members
  task: Humanoid
  mean: 3786.0
  lo: 3689.0
  hi: 3923.0
  bold: false
  match:
    group: reset
    reset.members: 5
- table: '13'
  subtable: ''
  subtable_title: ''
  row: reset 7 members
  task: HalfCheetah
  mean: 11748.0
  lo: 11543.0
  hi: 11894.0
  bold: false
  match:
    group: reset
    reset.members: 7
- table: '13'
  subtable: ''
  subtable_title: ''
  row: reset 7 members
  task: Hopper
  mean: 3123.0
  lo: 3024.0
  hi: 3361.0
  bold: true
  match:
    group: reset
    reset.members: 7
- table: '13'
  subtable: ''
  subtable_title: ''
  row: reset 7 members
  task: Walker2d
  mean: 3266.0
  lo: 2411.0
  hi: 4053.0
  bold: true
  match:
    group: reset
    reset.members: 7
- table: '13'
  subtable: ''
  subtable_title: ''
  row: reset 7 members
  task: Humanoid
  mean: 4104.0
  lo: 4023.0
  hi: 4254.0
  bold: true
  match:
    group: reset
    reset.members: 7
- table: '14'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: without reset
  task: HalfCheetah
  mean: 10893.0
  lo: 10077.0
  hi: 11231.0
  bold: true
  match:
    group: no_reset
    model.utd_mult: 1
- table: '14'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: without reset
  task: Hopper
  mean: 3455.0
  lo: 3378.0
  hi: 3588.0
  bold: false
  match:
    group: no_reset
    model.utd_mult: 1
- table: '14'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: without reset
  task: Walker2d
  mean: 3812.0
  lo: 2938.0
  hi: 4324.0
  bold: true
  match:
    group: no_reset
    model.utd_mult: 1
- table: '14'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: without reset
  task: Humanoid
  mean: 4012.0
  lo: 3885.0
  hi: 4311.0
  bold: true
  match:
    group: no_reset
    model.utd_mult: 1
- table: '14'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: $1\times10^4$
  task: HalfCheetah
  mean: 10031.0
  lo: 9917.0
  hi: 11231.0
  bold: false
  match:
    group: reset
    model.utd_mult: 1
    reset.interval: 10000
- table: '14'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: $1\times10^4$
  task: Hopper
  mean: 3123.0
  lo: 2980.0
  hi: 3310.0
  bold: false
  match:
    group: reset
    model.utd_mult: 1
    reset.interval: 10000
- table: '14'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: $1\times10^4$
  task: Walker2d
  mean: 2648.0
  lo: 2389.0
  hi: 3472.0
  bold: false
  match:
    group: reset
    model.utd_mult: 1
    reset.interval: 10000
- table: '14'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: $1\times10^4$
  task: Humanoid
  mean: 2736.0
  lo: 2699.0
  hi: 2868.0
  bold: false
  match:
    group: reset
    model.utd_mult: 1
    reset.interval: 10000
- table: '14'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: $2\times10^4$
  task: HalfCheetah
  mean: 10024.0
  lo: 10003.0
  hi: 11032.0
  bold: false
  match:
    group: reset
    model.utd_mult: 1
    reset.interval: 20000
- table: '14'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: $2\times10^4$
  task: Hopper
  mean: 3588.0
  lo: 3471.0
  hi: 3631.0
  bold: true
  match:
    group: reset
    model.utd_mult: 1
    reset.interval: 20000
- table: '14'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: $2\times10^4$
  task: Walker2d
  mean: 3612.0
  lo: 2435.0
  hi: 3921.0
  bold: false
  match:
    group: reset
    model.utd_mult: 1
    reset.interval: 20000
- table: '14'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: $2\times10^4$
  task: Humanoid
  mean: 3123.0
  lo: 2683.0
  hi: 3312.0
  bold: false
  match:
    group: reset
    model.utd_mult: 1
    reset.interval: 20000
- table: '14'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: $5\times10^4$
  task: HalfCheetah
  mean: 9974.0
  lo: 9910.0
  hi: 10214.0
  bold: false
  match:
    group: reset
    model.utd_mult: 1
    reset.interval: 50000
- table: '14'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: $5\times10^4$
  task: Hopper
  mean: 3401.0
  lo: 2847.0
  hi: 3621.0
  bold: false
  match:
    group: reset
    model.utd_mult: 1
    reset.interval: 50000
- table: '14'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: $5\times10^4$
  task: Walker2d
  mean: 3470.0
  lo: 2231.0
  hi: 3980.0
  bold: false
  match:
    group: reset
    model.utd_mult: 1
    reset.interval: 50000
- table: '14'
  subtable: a
  subtable_title: Model UTD ratio = 1x dUTD
  row: $5\times10^4$
  task: Humanoid
  mean: 3804.0
  lo: 3681.0
  hi: 3931.0
  bold: false
  match:
    group: reset
    model.utd_mult: 1
    reset.interval: 50000
- table: '14'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: without reset
  task: HalfCheetah
  mean: 11093.0
  lo: 10745.0
  hi: 11543.0
  bold: true
  match:
    group: no_reset
    model.utd_mult: 2
- table: '14'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: without reset
  task: Hopper
  mean: 3345.0
  lo: 2878.0
  hi: 3744.0
  bold: false
  match:
    group: no_reset
    model.utd_mult: 2
- table: '14'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: without reset
  task: Walker2d
  mean: 4133.0
  lo: 3974.0
  hi: 4275.0
  bold: true
  match:
    group: no_reset
    model.utd_mult: 2
- table: '14'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: without reset
  task: Humanoid
  mean: 4452.0
  lo: 4382.0
  hi: 4521.0
  bold: true
  match:
    group: no_reset
    model.utd_mult: 2
- table: '14'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: $1\times10^4$
  task: HalfCheetah
  mean: 10897.0
  lo: 10024.0
  hi: 11379.0
  bold: false
  match:
    group: reset
    model.utd_mult: 2
    reset.interval: 10000
- table: '14'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: $1\times10^4$
  task: Hopper
  mean: 3288.0
  lo: 3074.0
  hi: 3348.0
  bold: false
  match:
    group: reset
    model.utd_mult: 2
    reset.interval: 10000
- table: '14'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: $1\times10^4$
  task: Walker2d
  mean: 3961.0
  lo: 3811.0
  hi: 4132.0
  bold: false
  match:
    group: reset
    model.utd_mult: 2
    reset.interval: 10000
- table: '14'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: $1\times10^4$
  task: Humanoid
  mean: 3617.0
  lo: 3578.0
  hi: 3744.0
  bold: false
  match:
    group: reset
    model.utd_mult: 2
    reset.interval: 10000
- table: '14'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: $2\times10^4$
  task: HalfCheetah
  mean: 10937.0
  lo: 10023.0
  hi: 11832.0
  bold: false
  match:
    group: reset
    model.utd_mult: 2
    reset.interval: 20000
- table: '14'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: $2\times10^4$
  task: Hopper
  mean: 3643.0
  lo: 3526.0
  hi: 3825.0
  bold: true
  match:
    group: reset
    model.utd_mult: 2
    reset.interval: 20000
- table: '14'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: $2\times10^4$
  task: Walker2d
  mean: 3910.0
  lo: 3879.0
  hi: 3984.0
  bold: false
  match:
    group: reset
    model.utd_mult: 2
    reset.interval: 20000
- table: '14'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: $2\times10^4$
  task: Humanoid
  mean: 3904.0
  lo: 3895.0
  hi: 3921.0
  bold: false
  match:
    group: reset
    model.utd_mult: 2
    reset.interval: 20000
- table: '14'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: $5\times10^4$
  task: HalfCheetah
  mean: 10217.0
  lo: 10039.0
  hi: 12741.0
  bold: false
  match:
    group: reset
    model.utd_mult: 2
    reset.interval: 50000
- table: '14'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: $5\times10^4$
  task: Hopper
  mean: 3319.0
  lo: 3104.0
  hi: 3581.0
  bold: false
  match:
    group: reset
    model.utd_mult: 2
    reset.interval: 50000
- table: '14'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: $5\times10^4$
  task: Walker2d
  mean: 3712.0
  lo: 3411.0
  hi: 4012.0
  bold: false
  match:
    group: reset
    model.utd_mult: 2
    reset.interval: 50000
- table: '14'
  subtable: b
  subtable_title: Model UTD ratio = 2x dUTD
  row: $5\times10^4$
  task: Humanoid
  mean: 4312.0
  lo: 4156.0
  hi: 4482.0
  bold: false
  match:
    group: reset
    model.utd_mult: 2
    reset.interval: 50000
- table: '14'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: without reset
  task: HalfCheetah
  mean: 11783.0
  lo: 10121.0
  hi: 11984.0
  bold: true
  match:
    group: no_reset
    model.utd_mult: 5
- table: '14'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: without reset
  task: Hopper
  mean: 2374.0
  lo: 1143.0
  hi: 3792.0
  bold: false
  match:
    group: no_reset
    model.utd_mult: 5
- table: '14'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: without reset
  task: Walker2d
  mean: 3997.0
  lo: 3894.0
  hi: 4210.0
  bold: false
  match:
    group: no_reset
    model.utd_mult: 5
- table: '14'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: without reset
  task: Humanoid
  mean: 3546.0
  lo: 2478.0
  hi: 3901.0
  bold: false
  match:
    group: no_reset
    model.utd_mult: 5
- table: '14'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: $1\times10^4$
  task: HalfCheetah
  mean: 10103.0
  lo: 9701.0
  hi: 10421.0
  bold: false
  match:
    group: reset
    model.utd_mult: 5
    reset.interval: 10000
- table: '14'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: $1\times10^4$
  task: Hopper
  mean: 3970.0
  lo: 3771.0
  hi: 4310.0
  bold: true
  match:
    group: reset
    model.utd_mult: 5
    reset.interval: 10000
- table: '14'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: $1\times10^4$
  task: Walker2d
  mean: 4225.0
  lo: 3971.0
  hi: 4369.0
  bold: true
  match:
    group: reset
    model.utd_mult: 5
    reset.interval: 10000
- table: '14'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: $1\times10^4$
  task: Humanoid
  mean: 4032.0
  lo: 3897.0
  hi: 4183.0
  bold: false
  match:
    group: reset
    model.utd_mult: 5
    reset.interval: 10000
- table: '14'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: $2\times10^4$
  task: HalfCheetah
  mean: 11393.0
  lo: 11359.0
  hi: 12004.0
  bold: false
  match:
    group: reset
    model.utd_mult: 5
    reset.interval: 20000
- table: '14'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: $2\times10^4$
  task: Hopper
  mean: 3781.0
  lo: 2988.0
  hi: 4206.0
  bold: false
  match:
    group: reset
    model.utd_mult: 5
    reset.interval: 20000
- table: '14'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: $2\times10^4$
  task: Walker2d
  mean: 4128.0
  lo: 4011.0
  hi: 4341.0
  bold: false
  match:
    group: reset
    model.utd_mult: 5
    reset.interval: 20000
- table: '14'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: $2\times10^4$
  task: Humanoid
  mean: 4321.0
  lo: 3894.0
  hi: 4784.0
  bold: true
  match:
    group: reset
    model.utd_mult: 5
    reset.interval: 20000
- table: '14'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: $5\times10^4$
  task: HalfCheetah
  mean: 10174.0
  lo: 10071.0
  hi: 11014.0
  bold: false
  match:
    group: reset
    model.utd_mult: 5
    reset.interval: 50000
- table: '14'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: $5\times10^4$
  task: Hopper
  mean: 3148.0
  lo: 2719.0
  hi: 3782.0
  bold: false
  match:
    group: reset
    model.utd_mult: 5
    reset.interval: 50000
- table: '14'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: $5\times10^4$
  task: Walker2d
  mean: 4051.0
  lo: 3908.0
  hi: 4182.0
  bold: false
  match:
    group: reset
    model.utd_mult: 5
    reset.interval: 50000
- table: '14'
  subtable: c
  subtable_title: Model UTD ratio = 5x dUTD
  row: $5\times10^4$
  task: Humanoid
  mean: 3878.0
  lo: 3791.0
  hi: 3948.0
  bold: false
  match:
    group: reset
    model.utd_mult: 5
    reset.interval: 50000
- table: '14'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: without reset
  task: HalfCheetah
  mean: 11847.0
  lo: 10384.0
  hi: 12483.0
  bold: true
  match:
    group: no_reset
    model.utd_mult: 10
- table: '14'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: without reset
  task: Hopper
  mean: 2631.0
  lo: 1935.0
  hi: 3120.0
  bold: false
  match:
    group: no_reset
    model.utd_mult: 10
- table: '14'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: without reset
  task: Walker2d
  mean: 2398.0
  lo: 943.0
  hi: 3782.0
  bold: false
  match:
    group: no_reset
    model.utd_mult: 10
- table: '14'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: without reset
  task: Humanoid
  mean: 3135.0
  lo: 2916.0
  hi: 3289.0
  bold: false
  match:
    group: no_reset
    model.utd_mult: 10
- table: '14'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: $1\times10^4$
  task: HalfCheetah
  mean: 11385.0
  lo: 10472.0
  hi: 12014.0
  bold: false
  match:
    group: reset
    model.utd_mult: 10
    reset.interval: 10000
- table: '14'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: $1\times10^4$
  task: Hopper
  mean: 3807.0
  lo: 3711.0
  hi: 3965.0
  bold: true
  match:
    group: reset
    model.utd_mult: 10
    reset.interval: 10000
- table: '14'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: $1\times10^4$
  task: Walker2d
  mean: 3941.0
  lo: 3298.0
  hi: 4487.0
  bold: true
  match:
    group: reset
    model.utd_mult: 10
    reset.interval: 10000
- table: '14'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: $1\times10^4$
  task: Humanoid
  mean: 4261.0
  lo: 4197.0
  hi: 4271.0
  bold: true
  match:
    group: reset
    model.utd_mult: 10
    reset.interval: 10000
- table: '14'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: $2\times10^4$
  task: HalfCheetah
  mean: 11748.0
  lo: 11543.0
  hi: 11894.0
  bold: false
  match:
    group: reset
    model.utd_mult: 10
    reset.interval: 20000
- table: '14'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: $2\times10^4$
  task: Hopper
  mean: 3123.0
  lo: 3024.0
  hi: 3361.0
  bold: false
  match:
    group: reset
    model.utd_mult: 10
    reset.interval: 20000
- table: '14'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: $2\times10^4$
  task: Walker2d
  mean: 3266.0
  lo: 2411.0
  hi: 4053.0
  bold: false
  match:
    group: reset
    model.utd_mult: 10
    reset.interval: 20000
- table: '14'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: $2\times10^4$
  task: Humanoid
  mean: 4104.0
  lo: 4023.0
  hi: 4254.0
  bold: false
  match:
    group: reset
    model.utd_mult: 10
    reset.interval: 20000
- table: '14'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: $5\times10^4$
  task: HalfCheetah
  mean: 11385.0
  lo: 10459.0
  hi: 11814.0
  bold: false
  match:
    group: reset
    model.utd_mult: 10
    reset.interval: 50000
- table: '14'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: $5\times10^4$
  task: Hopper
  mean: 2651.0
  lo: 1910.0
  hi: 3208.0
  bold: false
  match:
    group: reset
    model.utd_mult: 10
    reset.interval: 50000
- table: '14'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: $5\times10^4$
  task: Walker2d
  mean: 2985.0
  lo: 2471.0
  hi: 3721.0
  bold: false
  match:
    group: reset
    model.utd_mult: 10
    reset.interval: 50000
- table: '14'
  subtable: d
  subtable_title: Model UTD ratio = 10x dUTD
  row: $5\times10^4$
  task: Humanoid
  mean: 3618.0
  lo: 3172.0
  hi: 4072.0
  bold: false
  match:
    group: reset
    model.utd_mult: 10
    reset.interval: 50000
# The paper's DMC aggregates (20 tasks of Table 3, raw returns, 5 seeds; point estimate and 95% CI). `view`:
# best_utd = the main-text DMC table, "the best results over different model UTD ratios" per method;
# per_utd = appendix Table 10, one subtable per model UTD (1x, 5x, 10x of the default 1/5).
# NOTE: the two disagree. The main text gives IQM 762 (without reset) and 783 (with reset) as the best over
# ratios, but the best IQMs of Table 10 are 687 (without reset, at 1x) and 700 (with reset, at 5x).
# `match`: the sweep axis values (presets/sweeps/dmc-utd.yaml; dmc.yaml runs the default ratio only).
aggregates:
- {table: dmc, view: best_utd, row: DreamerV2, match: {reset.target: none},
   iqm: [762, 716, 796], median: [772, 732, 814], mean: [765, 722, 801]}
- {table: dmc, view: best_utd, row: DreamerV2 + reset, match: {reset.target: model},
   iqm: [783, 732, 805], median: [791, 740, 819], mean: [786, 734, 810]}
- {table: '10', view: per_utd, row: without reset, match: {utd_mult: 1, reset.target: none},
   iqm: [687, 669, 720], mean: [702, 671, 719], median: [672, 652, 698]}
- {table: '10', view: per_utd, row: with reset, match: {utd_mult: 1, reset.target: model},
   iqm: [633, 621, 649], mean: [644, 630, 652], median: [639, 627, 660]}
- {table: '10', view: per_utd, row: without reset, match: {utd_mult: 5, reset.target: none},
   iqm: [617, 604, 629], mean: [631, 597, 661], median: [632, 611, 649]}
- {table: '10', view: per_utd, row: with reset, match: {utd_mult: 5, reset.target: model},
   iqm: [700, 674, 728], mean: [709, 688, 732], median: [676, 670, 691]}
- {table: '10', view: per_utd, row: without reset, match: {utd_mult: 10, reset.target: none},
   iqm: [534, 509, 551], mean: [620, 594, 644], median: [615, 600, 639]}
- {table: '10', view: per_utd, row: with reset, match: {utd_mult: 10, reset.target: model},
   iqm: [673, 660, 687], mean: [678, 669, 685], median: [674, 666, 680]}
