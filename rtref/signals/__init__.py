"""Signals and their exact references: the aliasing demos, and what every render is measured against.

- :mod:`rtref.signals.patterns`: the test signals (stripes, zone plate, edge, disk, Cook's
  comb, wagon wheel), evaluated at any sample positions;
- :mod:`rtref.signals.references`: exact references (box-filtered pixel values, exact
  coverage, Lambert's polygon irradiance, the moving disk, the thin lens's blur);
- :mod:`rtref.signals.predictions`: what sampling theory predicts (alias frequencies,
  phantom rings, the comb's alias period, the wagon wheel) and how it is measured;
- :mod:`rtref.signals.metrics`: RMSE, PSNR, SSIM and the aliasing measure;
- :mod:`rtref.signals.demos`: the lectures' demos, patterns rendered with the samplers.
"""
