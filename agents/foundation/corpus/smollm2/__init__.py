"""Answers of SmolLM2-135M-Instruct to the ten Karel tasks' prompts (real model output).

Recorded with :mod:`.record` (see README.md here for the model file's hash, the
decoding settings and the seeds); read it with ``load_corpus(task, corpus="smollm2")``
where the agents take a corpus name, or with ``read_recording`` on the files.
"""
