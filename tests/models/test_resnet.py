import pytest
import torch

from rfsg.models.resnet import ResNet9, RunningMeanAndVar, space_to_depth


@pytest.mark.parametrize("block", [2, 4])
def test_space_to_depth_matches_hand_indexing(block):
    x = torch.randn(2, 3, 8, 8)
    y = space_to_depth(x, block)
    c = x.shape[1]
    assert y.shape == (2, c * block * block, 8 // block, 8 // block)
    for dy in range(block):
        for dx in range(block):
            for ch in range(c):
                # Eq. 8: output channel (dy, dx, c) at (i, j) is input (block i + dy, block j + dx) of channel c.
                expected = x[:, ch, dy::block, dx::block]
                torch.testing.assert_close(y[:, dy * block * c + dx * c + ch], expected, rtol=0, atol=0)


@pytest.mark.parametrize("res", [64, 128])
def test_resnet9_stage_shapes(res):
    outs = ResNet9(3)(torch.randn(2, 3, res, res))
    sizes = [res // 4, res // 8, res // 16, res // 32]
    assert [tuple(o.shape) for o in outs] == [(2, c, s, s) for c, s in zip((32, 64, 128, 256), sizes)]


def test_resnet9_parameter_count_matches_official():
    assert sum(p.numel() for p in ResNet9(3).parameters()) == 1_227_072


def test_running_mean_and_var_merges_batches_and_freezes_in_eval():
    norm = RunningMeanAndVar(3).train()
    a, b = torch.randn(4, 3, 5, 5) * 2 + 1, torch.randn(6, 3, 5, 5) * 0.5 - 2
    norm(a)
    out_b = norm(b)
    # Chan's merge weights each batch by its size in images (habitat counts images, not pixels).
    mean_a, mean_b = a.mean((0, 2, 3)), b.mean((0, 2, 3))
    var_a, var_b = a.var((0, 2, 3), unbiased=False), b.var((0, 2, 3), unbiased=False)
    mean = (4 * mean_a + 6 * mean_b) / 10
    var = (4 * var_a + 6 * var_b + (mean_b - mean_a) ** 2 * 4 * 6 / 10) / 10
    torch.testing.assert_close(norm._mean.view(-1), mean)
    torch.testing.assert_close(norm._var.view(-1), var)
    assert norm._count.item() == 10
    torch.testing.assert_close(out_b, (b - mean.view(1, 3, 1, 1)) / var.clamp_min(1e-2).sqrt().view(1, 3, 1, 1))
    norm.eval()
    before = norm._mean.clone()
    norm(torch.randn(3, 3, 5, 5) + 10)
    assert torch.equal(norm._mean, before)


def _ddp_worker(rank, world, init_file, batches, out):
    torch.distributed.init_process_group("gloo", init_method=f"file://{init_file}", rank=rank, world_size=world)
    norm = RunningMeanAndVar(3).train()
    norm(batches[rank])
    out[rank] = torch.cat([norm._mean.view(-1), norm._var.view(-1), norm._count.view(1)])
    torch.distributed.destroy_process_group()


def test_running_mean_and_var_is_all_reduced_across_workers(tmp_path):
    """Two gloo workers with equal batch sizes end with the statistics of the two batches together."""
    mp = torch.multiprocessing.get_context("fork")  # fast; workers run single-threaded (conftest)
    batches = [torch.randn(4, 3, 5, 5), torch.randn(4, 3, 5, 5) * 3 + 2]
    with mp.Manager() as manager:
        out = manager.dict()
        procs = [mp.Process(target=_ddp_worker, args=(r, 2, tmp_path / "init", batches, out)) for r in range(2)]
        for p in procs:
            p.start()
        for p in procs:
            p.join(60)
        assert all(p.exitcode == 0 for p in procs)
        results = [out[0], out[1]]
    both = torch.cat(batches)
    expected = torch.cat([both.mean((0, 2, 3)), both.var((0, 2, 3), unbiased=False), torch.tensor([8.0])])
    for r in results:
        torch.testing.assert_close(r, expected, atol=1e-5, rtol=1e-5)
