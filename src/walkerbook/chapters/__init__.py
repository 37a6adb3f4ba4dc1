"""What each chapter reads and judges, one module per chapter (named as its study module):
typed views of the chapter's stored study results, and its claim verdicts — functions that
return :class:`walkerbook.claims.Verdict` values, each criterion with its measured value, so
that a notebook prints every criterion and records the verdict but computes none itself.

These modules never run a study's numerics and no study imports them: editing a verdict never
changes a study's stored result or its key.
"""
