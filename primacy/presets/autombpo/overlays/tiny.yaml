# Smoke-test sizes: 2 stages of 2 tiny MBPO runs on 2 cores in about a minute. Learns nothing.
stages: 2
runs: 2
epochs: 4
mbpo: [overlay=tiny, model.utd_mult=10, autombpo.interval=25]
