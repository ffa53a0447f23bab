# The default demo session: configuration 1, the whole pipeline, checked.
# capstan-run script resources/scripts/demo.yaml --out out/demo   (headless)
# The engine knows only what an operator of the real cell would (the cable
# as measured, its data sheet's tolerances, a friction guess, the tools'
# calibration with its residuals): the five configurations pass so in 25 of
# 25 runs (docs/measurements.md). `knowledge: perfect` instead tells the
# engine the simulated world exactly (an ablation).
- knowledge: operator
- load_scenario: config1
- camera: front
- run_pipeline: {}
- wait: {event: converged, timeout_s: 120}
- screenshot: first_contact.png
- wait: {event: done, timeout_s: 200}
- assert_classes: {U: 2}
- camera: top
- screenshot: done.png
- primitive: {type: A, direction: [0, 0, 1], distance_m: 0.03, speed_m_s: 0.01}
- wait: {time_s: 1.0}
