"""Run records, the part of a training run kept in git under results/: filing a run's record
(``filing``), reading records back (``reading``) into tables (``tables``) and learning curves
(``curves``), and the queue that trains results runs and files them (``run_queue``)."""
