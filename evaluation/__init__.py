"""The paper's evaluation: pancake flipping over random oven poses (SPEC §9), and its figures.

Uses every layer (plan text → knowledge base → constraint sets → executor), like the CLI.
"""
