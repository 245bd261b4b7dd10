# Hydra's default job logging (console and <run>/train.log), with the file opened at its first
# line instead of at launch: a launch refused before it logs anything leaves no file behind.
version: 1
formatters:
  simple:
    format: '[%(asctime)s][%(name)s][%(levelname)s] - %(message)s'
handlers:
  console:
    class: logging.StreamHandler
    formatter: simple
    stream: ext://sys.stdout
  file:
    class: logging.FileHandler
    formatter: simple
    filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
    delay: true
root:
  level: INFO
  handlers: [console, file]
disable_existing_loggers: false
