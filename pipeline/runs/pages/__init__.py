"""The pages of a run or a bench folder: ``report.html`` (self-contained: pictures, plots and
videos embedded), its sections, plots, rates with Wilson intervals and trial thumbnails."""
