"""Test doubles shipped with hsgm (not a product layer): a real local OpenAI-compatible server.

`hsgm.testing.mock_server` is used by the test suite and by `hsgm bench eval`; nothing in the
product layers imports it.
"""
