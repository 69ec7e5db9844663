import os
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)
GOLDEN = os.path.join(ROOT, "models", "golden")
CODEC_V2 = os.path.join(ROOT, "tests", "data", "codec_v2")


def golden_v2_bundle():
    """The v2 bundle of the golden vectors: v1's random golden encoder, tests/data/codec_v2's h_a
    and h_s, and the 64 scale tables."""
    from training.codec.bundle import Bundle
    from training.codec.hyperprior import scale_tables
    from training.codec.model_file import read_model

    def load(path):
        with open(path, "rb") as f:
            return read_model(f.read())
    return Bundle(load(os.path.join(GOLDEN, "random_model.egm")),
                  load(os.path.join(CODEC_V2, "hyper_encoder.egm")),
                  load(os.path.join(CODEC_V2, "hyper_decoder.egm")), scale_tables())
