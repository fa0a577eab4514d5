"""Runs the editor with one ImGui test engine test (the GUI drivers' shared frame): opens LIB,
calls ``steps(ctx, editor, result)`` inside the test, ends the window when the steps end (or
raise: a failure, not a timeout), and writes ``result`` (with ``completed``) to a JSON file."""

import json

from imgui_bundle import hello_imgui, imgui

from mtlstudio.app import main as app


def run_steps(lib: str, result_path: str, steps, *, frames: int = 600, **run_args) -> dict:
    result: dict = {}

    def register(ed):
        te = imgui.test_engine
        engine = hello_imgui.get_imgui_test_engine()
        test = te.register_test(engine, "editor", "steps")

        def run(ctx):
            try:
                steps(ctx, ed, result)
                result["completed"] = True
            finally:
                hello_imgui.get_runner_params().app_shall_exit = True

        test.test_func = run
        te.queue_test(engine, test)

    app.run(lib, register_tests=register, frames=frames, **run_args)
    with open(result_path, "w") as f:
        json.dump(result, f)
    return result
