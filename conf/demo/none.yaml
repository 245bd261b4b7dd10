# Baseline: no demonstration rows in any batch.
source: none
share: 0.0
