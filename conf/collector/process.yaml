# torchrl's multi-process collection: the worlds split over worker processes.
backend: process
workers: 2
