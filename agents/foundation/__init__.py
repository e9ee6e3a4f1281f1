"""The foundation-model layer: prompts, backends, recordings, the offline corpus.

InnateCoder asks a foundation model for programs that solve a task and harvests options
from them. This package builds the prompts (:func:`build_prompt`), talks to any
OpenAI-compatible server (:class:`OpenAICompatibleBackend`) or runs a local model
(:class:`LocalBackend`, grammar-constrained), records every call as JSONL
and replays recordings offline (:class:`ReplayBackend`), and bundles a hand-written
corpus of answers (:func:`load_corpus`) so the agents run with no model at all; the
MicroRTS counterparts are :func:`build_microrts_prompt` and :func:`load_microrts_corpus`.
"""

from __future__ import annotations

from innatecoder.agents.foundation.backends import (
    DUMMY_API_KEY,
    Backend,
    OpenAICompatibleBackend,
    generate_for_task,
)
from innatecoder.agents.foundation.constrain import program_grammar
from innatecoder.agents.foundation.corpus import (
    CORPUS_DIR,
    corpus_backend,
    corpus_path,
    load_corpus,
    load_corpus_recording,
)
from innatecoder.agents.foundation.errors import (
    BackendError,
    FoundationModelError,
    ModelLoadError,
    RecordingError,
    RecordingWarning,
    ReplayError,
)
from innatecoder.agents.foundation.local import LocalBackend
from innatecoder.agents.foundation.microrts_corpus import (
    load_microrts_corpus,
    load_microrts_corpus_recording,
    microrts_corpus_path,
)
from innatecoder.agents.foundation.microrts_prompts import (
    MICRORTS_MAPS,
    build_microrts_prompt,
)
from innatecoder.agents.foundation.prompts import (
    GRAMMAR,
    GUIDELINES,
    TASK_DESCRIPTIONS,
    TASKS,
    VARIANTS,
    build_prompt,
    task_description,
)
from innatecoder.agents.foundation.recording import (
    AnswerRecord,
    PromptRecord,
    Recording,
    RecordingWriter,
    prompt_id,
    read_recording,
)
from innatecoder.agents.foundation.replay import ReplayBackend

__all__ = [
    "AnswerRecord",
    "Backend",
    "BackendError",
    "CORPUS_DIR",
    "DUMMY_API_KEY",
    "FoundationModelError",
    "GRAMMAR",
    "GUIDELINES",
    "LocalBackend",
    "MICRORTS_MAPS",
    "ModelLoadError",
    "OpenAICompatibleBackend",
    "PromptRecord",
    "Recording",
    "RecordingError",
    "RecordingWarning",
    "RecordingWriter",
    "ReplayBackend",
    "ReplayError",
    "TASKS",
    "TASK_DESCRIPTIONS",
    "VARIANTS",
    "build_microrts_prompt",
    "build_prompt",
    "corpus_backend",
    "corpus_path",
    "generate_for_task",
    "load_corpus",
    "load_corpus_recording",
    "load_microrts_corpus",
    "load_microrts_corpus_recording",
    "microrts_corpus_path",
    "program_grammar",
    "prompt_id",
    "read_recording",
    "task_description",
]
