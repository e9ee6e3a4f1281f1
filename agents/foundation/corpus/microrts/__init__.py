"""The hand-written MicroRTS corpus (``<map>.jsonl``) and the script that writes it."""
