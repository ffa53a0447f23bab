# The default demo session: configuration 1, the whole pipeline, checked.
# capstan-run script resources/scripts/demo.yaml --out out/demo   (headless)
# The engine is told the simulated world exactly here (an ablation, not a
# result): with an operator's knowledge of the cell (calibration residuals,
# data-sheet tolerances) the pipeline does not yet pass configuration 1
# reliably (docs/measurements.md "Operator knowledge"). Remove this line to
# see it as a real cell would.
- knowledge: perfect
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
