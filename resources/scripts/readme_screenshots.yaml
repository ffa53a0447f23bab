# The README's console screenshots: configurations 1, 2 and 4 at the end of
# the whole pipeline, with only what an operator of the cell knows.
# capstan-console --script resources/scripts/readme_screenshots.yaml --out docs/img
- load_scenario: config1
- camera: front
- run_pipeline: {}
- wait: {event: done, timeout_s: 200}
- screenshot: console_config1.png
- load_scenario: config2
- camera: front
- run_pipeline: {}
- wait: {event: done, timeout_s: 200}
- screenshot: console_config2.png
- load_scenario: config4
- camera: front
- run_pipeline: {}
- wait: {event: done, timeout_s: 200}
- screenshot: console_config4.png
