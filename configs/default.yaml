# Default configuration of the pick-and-place pipeline.
# Units: metres, seconds; angles in degrees (keys *_deg); percentages in percent (keys *_pct).

detector:
  # The paper's step 1 and Table 1 ("Initialization of variables").
  work_size: 220      # step 2: the image is resized to 220 x 220 work pixels
  threshold: 0.9      # step 3: gray level (0-1) above which a pixel is white background
  A: 50               # box rows along the closing axis: opening + tip thickness (work px)
  B: 30               # box columns: finger width (work px); A=50, B=30 as in Tables 2-3
  stride: 10          # box displacement between cuts (work px)
  grade_deg: 5        # rotation step of the image (Table 1: Grade)
  inc_max_deg: 15     # largest section inclination (Table 1: Inc max)
  pmax_pct: 90        # Eq. 3 (Table 1: Pmax)
  pmin_pct: 20        # Eq. 4 (Table 1: Pmin)
  pg_pct: 10          # Eq. 6: share of A taken by each tip (Table 1: Pg)
  wh_pct: 98          # Eq. 8: noise factor (Table 1: wh)
  top_k_area: 10      # step 15: the 10 largest cuts compete on |inc|
