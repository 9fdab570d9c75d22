"""What the results say: the diagnosis of a trained agent against the DP (``diagnosis``), the decoding-order study
(``decoding_study``), the learning study's tables (``study``), their statistics (``stats``) and plots
(``plotting``)."""
