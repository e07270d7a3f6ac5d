# Official MBPO's dynamics model (jannerm/mbpo): 4 hidden layers of 200 with swish,
# instead of the paper's Table 7 (4x400, ReLU).
model:
  hidden: [200, 200, 200, 200]
  act: swish
