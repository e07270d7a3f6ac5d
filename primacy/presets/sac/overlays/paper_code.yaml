# overlay=paper_code changes how MBPO trains its dynamics model (presets/mbpo/overlays/paper_code.yaml).
# SAC alone has no model, so nothing changes here; the file exists so that every sweep preset,
# SAC groups included, accepts `overlay=paper_code`.
{}
