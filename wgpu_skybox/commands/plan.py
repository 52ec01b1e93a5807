"""``wgpu-skybox plan``: what the renderer builds for a scene, and what a frame does."""

from __future__ import annotations

from .options import add_scene_options, add_size, scene_and_settings

NAME = "plan"


def add_parser(commands) -> None:
    """The plan command's options."""
    plan = commands.add_parser("plan", help="print what the renderer builds for a scene")
    plan.add_argument("--json", action="store_true", help="print the plan as JSON (default text)")
    add_size(plan, "the frame size the memory estimate is for")
    add_scene_options(plan, "plan")


def run(args) -> None:
    import json

    from ..plan.make import make_plan
    from ..skies.cache import cache_path, is_cached
    from ..skies.images import clamped_in

    scene, settings = scene_and_settings(args)
    plan = make_plan(scene, settings, clamped_in(scene.sky))
    data = plan.to_json()
    data["memory_bytes"] = plan.memory_bytes(args.size)
    cached_at = None
    if plan.cubemap is not None and plan.cubemap.bake == "cpu":
        cached = is_cached(plan.cubemap)
        data["cubemap"]["cached"] = cached
        cached_at = str(cache_path(plan.cubemap)) if cached else None
    text = plan.describe(cached_at) + "\n" + plan.describe_memory(args.size)
    print(json.dumps(data, indent=2) if args.json else text)
