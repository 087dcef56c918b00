"""The grounded_sam adapter end to end on tiny randomly initialised GroundingDINO and SAM checkpoints.

The models are built from transformers configs here (a few thousand parameters, a ten-word vocabulary),
saved with save_pretrained and loaded back by the adapter's own code: what is tested is its loading,
pre/post-processing, thresholds and the lifting of masks into instances, not what the weights say.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("transformers")
torch = pytest.importorskip("torch")

from omnimanip_cli.errors import NotBuiltError  # noqa: E402
from omnimanip_cli.perception import grounded_sam as gs  # noqa: E402
from omnimanip_cli.perception.config import GeometricSegmentParams, GroundedSamParams  # noqa: E402
from omnimanip_cli.perception.errors import NothingOnPlaneError  # noqa: E402

VOCAB = ["[PAD]", "[UNK]", "[CLS]", "[SEP]", "[MASK]", ".", "cup", "block", "can", "object"]
QUERIES = 8


@pytest.fixture(scope="module")
def checkpoints(tmp_path_factory):
    import transformers as tf

    root = tmp_path_factory.mktemp("tiny_models")
    (root / "vocab.txt").write_text("\n".join(VOCAB) + "\n")
    torch.manual_seed(0)
    dino = tf.GroundingDinoForObjectDetection(tf.GroundingDinoConfig(
        backbone_config=tf.SwinConfig(image_size=64, patch_size=4, embed_dim=8, depths=[1, 1, 1, 1],
                                      num_heads=[1, 1, 1, 1], window_size=2, out_indices=[2, 3, 4]),
        text_config=tf.BertConfig(vocab_size=len(VOCAB), hidden_size=32, num_hidden_layers=1, num_attention_heads=2,
                                  intermediate_size=32, max_position_embeddings=64),
        d_model=32, encoder_layers=1, decoder_layers=2, encoder_ffn_dim=16, decoder_ffn_dim=16,
        encoder_attention_heads=2, decoder_attention_heads=2, num_queries=QUERIES, max_text_len=32,
        encoder_n_points=1, decoder_n_points=1))
    dino_proc = tf.GroundingDinoProcessor(
        image_processor=tf.GroundingDinoImageProcessor(size={"shortest_edge": 64, "longest_edge": 96}),
        tokenizer=tf.BertTokenizer(str(root / "vocab.txt")))
    sam = tf.SamModel(tf.SamConfig(
        vision_config=tf.SamVisionConfig(hidden_size=16, output_channels=16, num_hidden_layers=1, num_attention_heads=1,
                                         image_size=64, patch_size=16, window_size=2, global_attn_indexes=[0],
                                         num_pos_feats=8),
        prompt_encoder_config=tf.SamPromptEncoderConfig(hidden_size=16, image_size=64, patch_size=16,
                                                        mask_input_channels=4),
        mask_decoder_config=tf.SamMaskDecoderConfig(hidden_size=16, mlp_dim=16, num_hidden_layers=1,
                                                    num_attention_heads=2, iou_head_hidden_dim=16)))
    sam_proc = tf.SamProcessor(image_processor=tf.SamImageProcessor(
        size={"longest_edge": 64}, pad_size={"height": 64, "width": 64},
        mask_size={"longest_edge": 16}, mask_pad_size={"height": 16, "width": 16}))
    for model, proc, name in ((dino, dino_proc, "dino"), (sam, sam_proc, "sam")):
        model.save_pretrained(root / name)
        proc.save_pretrained(root / name)
    return root / "dino", root / "sam"


def _params(checkpoints, **kw) -> GroundedSamParams:
    dino, sam = checkpoints
    return GroundedSamParams(grounding_dino_path=str(dino), sam_path=str(sam), prompt="Cup, block", **kw)


@pytest.fixture(scope="module")
def models(checkpoints):
    return gs.load_models(_params(checkpoints))


def test_load_models_reads_the_local_folders(models):
    assert set(models) == {"dino_processor", "dino", "sam_processor", "sam"}
    assert not models["dino"].training and not models["sam"].training
    assert models["dino"].config.num_queries == QUERIES


def test_detect_gives_boxes_in_pixels_inside_the_image(models, checkpoints, views):
    frames, _ = views
    rgb = frames[0].rgb
    h, w = rgb.shape[:2]
    boxes, scores, phrases = gs.detect(models, rgb, _params(checkpoints, box_threshold=0.0, text_threshold=0.0))
    assert boxes.shape == (QUERIES, 4) and scores.shape == (QUERIES,) and len(phrases) == QUERIES
    assert np.isfinite(boxes).all() and (boxes[:, :2] <= boxes[:, 2:]).all()
    assert (boxes[:, [0, 2]] >= 0).all() and (boxes[:, [0, 2]] <= w - 1).all()
    assert (boxes[:, [1, 3]] >= 0).all() and (boxes[:, [1, 3]] <= h - 1).all()
    assert ((scores >= 0) & (scores <= 1)).all()
    assert all("[" not in p and not p.endswith(".") for p in phrases)  # special tokens and periods stripped
    assert any(p for p in phrases)


def test_box_threshold_keeps_only_higher_scores(models, checkpoints, views):
    frames, _ = views
    _, all_scores, _ = gs.detect(models, frames[0].rgb, _params(checkpoints, box_threshold=0.0, text_threshold=0.0))
    cut = float(np.median(all_scores))
    boxes, scores, _ = gs.detect(models, frames[0].rgb, _params(checkpoints, box_threshold=cut, text_threshold=0.0))
    assert len(boxes) == int((all_scores > cut).sum()) and (scores > cut).all()
    none, s0, p0 = gs.detect(models, frames[0].rgb, _params(checkpoints, box_threshold=1.0))
    assert none.shape == (0, 4) and s0.shape == (0,) and p0 == []


def test_sam_gives_one_full_size_mask_per_box(models, checkpoints, views):
    frames, _ = views
    rgb = frames[0].rgb
    params = _params(checkpoints, box_threshold=0.0, text_threshold=0.0)
    boxes, _, _ = gs.detect(models, rgb, params)
    masks = gs.segment_boxes(models, rgb, boxes[:3], params)
    assert masks.shape == (3,) + rgb.shape[:2] and masks.dtype == bool
    assert gs.segment_boxes(models, rgb, boxes[:0], params).shape == (0,) + rgb.shape[:2]


def test_end_to_end_masks_become_instances_labelled_in_every_camera(models, checkpoints, views, monkeypatch):
    frames, _ = views
    params = _params(checkpoints, box_threshold=0.0, text_threshold=0.0)
    monkeypatch.setattr(gs, "load_models", lambda p: models)  # the same tiny models, loaded once
    seg = gs.grounded_sam_segmentation(frames, params, GeometricSegmentParams())
    boxes, scores, _ = gs.detect(models, frames[0].rgb, params)
    masks = gs.segment_boxes(models, frames[0].rgb, boxes, params)
    kept = gs.dedupe(masks, scores)
    assert 1 <= len(seg.instances) <= len(kept)
    assert {f.name for f in frames} == set(seg.labels)
    for f in frames:
        lab = seg.labels[f.name]
        assert lab.shape == (f.height, f.width)
        assert set(np.unique(lab)) <= {0} | {i.id for i in seg.instances}
    from scipy.ndimage import binary_dilation

    near = binary_dilation(masks[kept].any(axis=0), iterations=3)  # the nearest-point rule fills mask edges
    for inst in seg.instances:
        assert len(inst.points) > 0 and np.isfinite(inst.points).all()
        own = seg.labels[frames[0].name] == inst.id
        assert own.any() and not (own & ~near).any()  # its first-camera pixels come from the masks


def test_no_box_over_the_threshold_is_a_clear_error(models, checkpoints, views, monkeypatch):
    frames, _ = views
    monkeypatch.setattr(gs, "load_models", lambda p: models)
    with pytest.raises(NothingOnPlaneError, match="no object"):
        gs.grounded_sam_segmentation(frames, _params(checkpoints, box_threshold=1.0), GeometricSegmentParams())


def test_without_weights_the_message_says_what_to_download_and_where(tmp_path, checkpoints):
    dino, _ = checkpoints
    with pytest.raises(NotBuiltError) as e:
        gs.load_models(GroundedSamParams(grounding_dino_path=str(dino)))
    assert "segment.grounded_sam.sam_path" in str(e.value) and "facebook/sam-vit-base" in str(e.value)
    with pytest.raises(NotBuiltError) as e:
        gs.load_models(GroundedSamParams(grounding_dino_path=str(tmp_path), sam_path=str(tmp_path)))
    assert "config.json missing" in str(e.value) and "grounding-dino-tiny" in str(e.value)
