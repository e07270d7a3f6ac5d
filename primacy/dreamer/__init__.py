"""DreamerV2 with transition-predictor resetting (the paper, Sec. 4.1 and Appendix B)."""
